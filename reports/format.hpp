// Number and entry text shared by the emitters: formatting only, no statistics.
#pragma once
#include <string>

#include "reports/table.hpp"

namespace erts::reports {

// Fixed decimals; +inf is "never", -inf "-inf", NaN "n/a".
std::string fixed(double v, int digits);

// An entry as plain text: "402.3 [380.1, 420.0]" when every seed reached, "7/10 reached,
// median 4500" when some did not, "never (0/10 reached)" when none did, "n/a" without data.
std::string entry_text(const Entry& e, const Column& c);

// The paper value ("289.2", "never") or "" when there is none.
std::string paper_text(const Entry& e, const Column& c);

// Row label with its failures: "ERTS (kappa=2.0) (2/10 failed)".
std::string row_text(const Row& r);

// "%.17g" (round-trips), "inf" / "-inf", "" for NaN: the CSV number format.
std::string exact(double v);

// Direction words for the caption: "higher is better" etc.
const char* better_text(Better b);

}  // namespace erts::reports
