#pragma once
// Free-text control instruction -> canonical class (MALT-Drive Sections 3.1 and 3.5).
//
// A generated instruction is plannable only when it exactly matches or normalises to one of the 30
// classes; ambiguous or unsupported text is routed to the conservative fallback. Normalisation is
// deterministic and table-driven (no regular expressions):
//   1. surface: ASCII lower-case; apostrophes dropped ("don't" -> "dont"); every other non-alphanumeric
//      byte (punctuation, hyphens, non-ASCII) is a separator; whitespace collapsed;
//   2. filler words dropped anywhere (articles, "please", ...), then leading politeness/modal prefixes
//      ("could you", "you should", ...) and trailing qualifiers ("if possible", "here", ...) stripped;
//   3. one left-to-right pass of phrase rewrites, longest match first ("slow down" -> "decelerate",
//      "switch to" -> "change to", "car ahead" -> "leading vehicle", ...);
//   4. the resulting key is looked up in the phrase table (canonical texts, paraphrases, known ambiguous
//      and known unsupported phrases, all passed through steps 1-3 when the table is built);
//   5. otherwise the key is split at "or" (alternatives: ambiguous unless all agree) and at clause
//      connectives ("and", "then", "while", "with"); the clauses are looked up and combined by the
//      combination table (e.g. a left lane change + "yield" -> "change lane and yield", side left).
//      Two clauses that no rule combines are ambiguous.
// Anything else is unsupported. See docs/instructions.md for the full tables.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cf/core/instruction_library.hpp"

namespace cf::core {

enum class NormalizeStatus {
  kExact,        ///< the text is byte-identical to a canonical text
  kNormalized,   ///< the text normalises to exactly one class
  kAmbiguous,    ///< the text matches several classes and nothing decides between them
  kUnsupported,  ///< nothing in the library matches
};

/// Outcome of normalising one instruction.
struct NormalizeResult {
  NormalizeStatus status = NormalizeStatus::kUnsupported;
  /// The matched class (kExact / kNormalized), pointing into instruction_library(); nullptr otherwise.
  const InstructionClass* cls = nullptr;
  /// For side_from_scene classes: the side the text stated ("merge left with deceleration" -> left).
  std::optional<Side> side_hint;
  /// For kAmbiguous: the competing class ids, in library order, without duplicates.
  std::vector<std::string_view> candidates;
  /// The normalised key after steps 1-3 (empty for empty input).
  std::string normalized_text;
  /// Which table entry or rule decided, e.g. `paraphrase "switch to the left lane"`,
  /// `combination change_to_the_left_lane + yield`, `canonical text`.
  std::string rule;
  /// One human-readable sentence explaining the decision (for ambiguous/unsupported: why).
  std::string explanation;

  /// True for kExact and kNormalized (the instruction may be planned, subject to executability).
  bool is_matched() const { return cls != nullptr; }
};

/// Normalises `text` to a library class. Never fails: bad text is kUnsupported with an explanation.
NormalizeResult normalize_instruction(std::string_view text);

/// Steps 1-3 only: the lookup key for `text` (exposed for tests and the CLI's --explain output).
std::string normalization_key(std::string_view text);

/// Number of rows in the built-in phrase table (canonical texts + paraphrases + ambiguous + unsupported).
std::size_t phrase_table_size();

/// Consistency problems in the built-in tables (a row whose key collides with a different row, a row
/// naming an unknown class id, a canonical text that does not map to its own class). Empty when sane.
std::vector<std::string> phrase_table_problems();

std::string_view to_string(NormalizeStatus s);

}  // namespace cf::core
