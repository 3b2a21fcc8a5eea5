#pragma once
// The built-in scenarios of `unidyn sim` (`--scenario NAME`, `--list`): scenario files held as text, read by the
// same strict reader as a file (scenario.hpp), so `unidyn sim --scenario NAME --print-scenario` is a file a user
// can start from. Their robots are built in (robot.model: models/space_robot.hpp), so the installed tool needs no
// data files.

#include <string>
#include <vector>

namespace unidyn::cli {

struct BuiltinScenario {
  const char* name;
  const char* summary;  // one line, for --list and the summary's title
  std::string json;
};

const std::vector<BuiltinScenario>& builtinScenarios();

/// The built-in scenario `name`; a UsageError listing them (with the closest name) if there is none.
const BuiltinScenario& findBuiltinScenario(const std::string& name);

}  // namespace unidyn::cli
