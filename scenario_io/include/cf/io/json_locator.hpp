#pragma once
// cf::io::JsonLocator: maps JSON pointers to source positions (line:column), because nlohmann::json keeps
// no positions. Used by the JSON readers only when they have diagnostics to report.

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cf::io {

/// A 1-based position in a text. `column` counts Unicode code points (UTF-8 continuation bytes are not
/// counted; a tab is one column), `line` counts '\n'-terminated lines.
struct TextPosition {
  int line = 1;
  int column = 1;
  friend bool operator==(const TextPosition&, const TextPosition&) = default;
};

/// Position of the byte at `offset` (0-based) in `text`. Offsets past the end give the position just after
/// the last character.
TextPosition position_of_offset(std::string_view text, std::size_t offset);

/// Escapes one reference token for a JSON pointer (RFC 6901: '~' -> "~0", '/' -> "~1").
std::string json_pointer_escape(std::string_view token);

/// An index from JSON pointer (RFC 6901, e.g. "/agents/3/pose/2"; "" is the whole document) to where that
/// value starts in the text, and, for object members, where its key starts.
///
/// The text is scanned once in the constructor. Precondition: `text` is syntactically valid JSON (as
/// accepted by nlohmann::json). On invalid text the index covers the part before the first error and
/// `complete()` is false. When an object repeats a key, the index holds the LAST occurrence (the one
/// nlohmann::json keeps).
class JsonLocator {
 public:
  explicit JsonLocator(std::string_view text);

  /// Where the value at `pointer` starts (its first character: '{', '[', '"', digit, '-', t/f/n).
  std::optional<TextPosition> value(std::string_view pointer) const;
  /// Where the key of the object member at `pointer` starts (its opening quote); nullopt for array
  /// elements, the root, and unknown pointers.
  std::optional<TextPosition> key(std::string_view pointer) const;
  /// The position of `pointer`'s value, or of its nearest ancestor that exists (e.g. the enclosing object
  /// for a missing member); the document start when nothing matches.
  TextPosition nearest(std::string_view pointer) const;

  /// Pointers of numbers whose value is not representable as a finite double (e.g. 1e400), in document
  /// order. nlohmann::json refuses such documents with an out_of_range error that carries no position.
  const std::map<std::size_t, std::string>& non_finite_numbers() const { return non_finite_; }
  /// Literal text of the non-finite number starting at byte offset `offset` (a key of non_finite_numbers()).
  std::string number_text(std::size_t offset) const;
  /// Position of a byte offset in the scanned text.
  TextPosition position(std::size_t offset) const;

  bool complete() const { return complete_; }
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    std::size_t value_offset = 0;
    std::optional<std::size_t> key_offset;
  };
  std::string_view text_;
  std::map<std::string, Entry> entries_;
  std::map<std::size_t, std::string> non_finite_;  ///< byte offset -> pointer
  std::vector<std::size_t> line_starts_;           ///< byte offset of the first byte of each line
  bool complete_ = false;

  friend class JsonScanner;
};

}  // namespace cf::io
