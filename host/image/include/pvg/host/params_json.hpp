// Controller parameters as a small JSON file, for `pvg pack --params FILE`
// (docs/image-format.md, "Controller parameters file"). Every field is optional and
// keeps the value it had (start from ControllerParams' defaults); unknown fields and
// values outside the documented ranges (ParamRanges) are errors naming the field.
#pragma once

#include <string>

#include "pvg/guide/params.hpp"

namespace pvg::host {

// Returns "" or "<source>: <field>: <problem>".
std::string parse_params_json(const std::string& text, const std::string& source, ControllerParams<double>& params);
std::string read_params_json(const std::string& path, ControllerParams<double>& params);

// "" when every field is inside its documented range, else the first field outside and its range.
std::string check_params(const ControllerParams<double>& params);

std::string params_to_json(const ControllerParams<double>& params);

}  // namespace pvg::host
