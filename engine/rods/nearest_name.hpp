// "Did you mean ...?" for a misspelt name (a parameter in a config file, --set or the protocol).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rods {

// The candidate nearest to `word` in edit distance (insertions, deletions, substitutions), if
// it is close enough to be a plausible typo: at most max(1, |word| / 3) edits, so "ell_0" gives
// "ell0" and "nu" gives "mu", but "x" gives nothing. Ties go to the earlier candidate.
std::optional<std::string> nearest_name(std::string_view word, const std::vector<std::string_view>& candidates);

}  // namespace rods
