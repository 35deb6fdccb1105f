#pragma once
// How the panels present the 28 PPTBF parameters: the name of the published file format (the
// paper's parameter names), a tooltip with the role, and names for the integer choices.
#include <vector>

namespace spt::viewer {

struct ParamUi {
  const char* group;    // "point process", "window", "feature", "distortion"
  const char* tooltip;  // what it does
  std::vector<const char*> choices;  // integer parameters with named values (empty: a number)
  float uiLo, uiHi;     // slider range (the allowed range may be wider; typed values are clamped to it)
};
const ParamUi& paramUi(int index);  // 0..27

}  // namespace spt::viewer
