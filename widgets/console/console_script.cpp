#include "console/console_script.hpp"

#include <fstream>
#include <sstream>

#include "geometry/errors.hpp"

namespace air::console {

const std::vector<ScriptVerb>& scriptVerbs() {
  static const std::vector<ScriptVerb> verbs = {
      {"wait", 1, 1, "wait N: until the frame loop made N more frames"},
      {"wait-seconds", 1, 1, "wait-seconds S: wall-clock seconds"},
      {"wait-wizard", 0, 1, "wait-wizard [TIMEOUT_S]: until the calibration wizard finished"},
      {"key", 1, 1, "key K: a key press (h, 1, 2, 3, w, c, a, r, Left, Up, ...)"},
      {"slider", 2, 2, "slider NAME VALUE: move a slider (in the unit its label gives)"},
      {"button", 1, 1, "button NAME: click a button"},
      {"screenshot", 1, 1, "screenshot NAME: DIR/NAME-console.png and DIR/NAME-projector.png"},
      {"placement", 2, 4,
       "placement move DX DY DZ | rotate x|y|z DEG | scale S: drag the pipes' box widget"},
      {"save-settings", 1, 1, "save-settings FILE"},
      {"load-settings", 1, 1, "load-settings FILE"},
      {"save-placement", 1, 1, "save-placement FILE"},
      {"load-placement", 1, 1, "load-placement FILE"},
      {"load-layout", 1, 1, "load-layout FILE: another pipe layout"},
      {"load-panorama", 1, 1, "load-panorama FILE: another equirectangular image"},
      {"projector-monitor", 1, 1, "projector-monitor NAME|INDEX|windowed"},
      {"quit", 0, 0, "quit: end the run"},
  };
  return verbs;
}

std::vector<ScriptAction> loadScript(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "", "cannot be read");
  std::vector<ScriptAction> out;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (const auto hash = text.find('#'); hash != std::string::npos) text.erase(hash);
    std::istringstream words(text);
    ScriptAction a;
    a.line = line;
    if (!(words >> a.verb)) continue;
    for (std::string w; words >> w;) a.args.push_back(w);
    const ScriptVerb* verb = nullptr;
    for (const ScriptVerb& v : scriptVerbs())
      if (a.verb == v.verb) verb = &v;
    const std::string where = "line " + std::to_string(line);
    if (verb == nullptr) {
      std::string known;
      for (const ScriptVerb& v : scriptVerbs())
        known += std::string(known.empty() ? "" : ", ") + v.verb;
      throw FileError(path, where, "unknown action '" + a.verb + "' (known: " + known + ")");
    }
    const int n = static_cast<int>(a.args.size());
    if (n < verb->min_args || n > verb->max_args)
      throw FileError(path, where, "wrong number of arguments; usage: " + std::string(verb->help));
    out.push_back(std::move(a));
  }
  return out;
}

double scriptNumber(const ScriptAction& a, size_t index) {
  const std::string& w = a.args.at(index);
  size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(w, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != w.size())
    throw InvalidInput("script line " + std::to_string(a.line) + ": '" + w + "' is not a number");
  return v;
}

}  // namespace air::console
