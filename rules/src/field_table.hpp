#pragma once
// Private: the table of threshold fields (JSON group/key, accessor, allowed range).

#include <cstdint>
#include <vector>

#include "cf/rules/thresholds.hpp"

namespace cf::rules::detail {

struct FieldSpec {
  const char* group;
  const char* key;
  double* (*get_double)(Thresholds&);        ///< set for number fields
  std::int64_t* (*get_i64)(Thresholds&);     ///< set for integer fields
  double min;
  bool exclusive_min;
  double max;  ///< inclusive
};

/// In struct order; thresholds_json writes in this order.
const std::vector<FieldSpec>& field_table();

}  // namespace cf::rules::detail
