#pragma once
// Scripted console runs (`air console --script FILE --screenshot DIR`): one action per line,
// played in order by the console window exactly as the operator's own keys, slider moves and
// clicks (README "The console" lists the actions). '#' starts a comment.
#include <string>
#include <vector>

namespace air::console {

struct ScriptAction {
  std::string verb;               ///< e.g. "wait", "key", "slider", "button", "screenshot"
  std::vector<std::string> args;  ///< the words after it
  int line = 0;                   ///< 1-based line in the file
};

/// The verbs a script may use, each with its argument count range (for the parser's checks).
struct ScriptVerb {
  const char* verb;
  int min_args;
  int max_args;
  const char* help;
};
const std::vector<ScriptVerb>& scriptVerbs();

/// Reads and checks a script. Throws FileError naming the file and "line N" for an unknown verb
/// or a wrong number of arguments, and the file when it cannot be read.
std::vector<ScriptAction> loadScript(const std::string& path);

/// Parses a number argument; throws InvalidInput naming the line and the word.
double scriptNumber(const ScriptAction& action, size_t index);

}  // namespace air::console
