// The range a setting is held to ([lo, hi], either end open), and how to say it to a person.
// A contact law states its parameters' ranges with it (contact/contact_law.h); the server's case
// field table states every other field's (server/case/case_fields.h), and both check a value the
// same way, with the same words.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

namespace sabodem {

struct FieldRange {
  double lo = -INFINITY, hi = INFINITY;
  bool lo_open = false, hi_open = false;

  // [lo, hi], (lo, hi], [lo, hi), (lo, hi): the four ways a table states a range
  static constexpr FieldRange closed(double lo, double hi) { return {lo, hi, false, false}; }
  static constexpr FieldRange above(double lo, double hi) { return {lo, hi, true, false}; }
  static constexpr FieldRange below(double lo, double hi) { return {lo, hi, false, true}; }
  static constexpr FieldRange open(double lo, double hi) { return {lo, hi, true, true}; }

  bool contains(double v) const {
    const bool ok_lo = lo_open ? v > lo : v >= lo;
    const bool ok_hi = hi_open ? v < hi : v <= hi;
    return ok_lo && ok_hi;
  }
  // "must be in (0, 1000]"
  std::string rule() const {
    return std::string("must be in ") + (lo_open ? "(" : "[") + number(lo) + ", " + number(hi) +
           (hi_open ? ")" : "]");
  }
  // A value as a person reads it: six significant digits.
  static std::string number(double v) {
    std::ostringstream os;
    os.precision(6);
    os << v;
    return os.str();
  }
};

}  // namespace sabodem
