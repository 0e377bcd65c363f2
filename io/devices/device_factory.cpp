#include "devices/device_factory.hpp"

#include <sstream>

#include "devices/firmata_board.hpp"
#include "devices/freenect_source.hpp"
#include "devices/maestro_board.hpp"
#include "devices/openni2_source.hpp"
#include "geometry/errors.hpp"

namespace air::dev {

namespace {

struct Spec {
  std::string kind;
  std::string target;
  std::vector<std::pair<std::string, std::string>> options;
};

[[noreturn]] void badOption(const std::string& spec, const std::string& what,
                            const std::string& hint) {
  throw InvalidInput(spec + ": option '" + what + "' " + hint);
}

Spec parse(const std::string& spec) {
  Spec s;
  std::string head = spec;
  const auto comma = spec.find(',');
  if (comma != std::string::npos) {
    head = spec.substr(0, comma);
    std::stringstream rest(spec.substr(comma + 1));
    std::string item;
    while (std::getline(rest, item, ',')) {
      const auto eq = item.find('=');
      if (eq == std::string::npos) badOption(spec, item, "needs a value");
      s.options.emplace_back(item.substr(0, eq), item.substr(eq + 1));
    }
  }
  const auto colon = head.find(':');
  s.kind = head.substr(0, colon);
  if (colon != std::string::npos) s.target = head.substr(colon + 1);
  return s;
}

int toInt(const std::string& spec, const std::string& key, const std::string& value) {
  try {
    std::size_t used = 0;
    const int v = std::stoi(value, &used);
    if (used == value.size()) return v;
  } catch (const std::exception&) {
  }
  throw InvalidInput(spec + ": " + key + "=" + value + " is not a number");
}

}  // namespace

std::unique_ptr<RgbdSource> openRgbdSource(const std::string& spec,
                                           const std::optional<RgbdIntrinsics>& intrinsics) {
  const bool oni_file = spec.size() > 4 && spec.compare(spec.size() - 4, 4, ".oni") == 0;
  const Spec s = parse(spec);
  if (oni_file || s.kind == "oni" || s.kind == "openni2") {
    OpenNi2Options o;
    o.uri = oni_file && s.kind != "oni" && s.kind != "openni2" ? spec : s.target;
    o.intrinsics = intrinsics;
    return std::make_unique<OpenNi2Source>(o);
  }
  if (s.kind == "freenect") {
    FreenectOptions o;
    o.intrinsics = intrinsics;
    if (!s.target.empty()) {
      const bool number = s.target.find_first_not_of("0123456789") == std::string::npos;
      if (number)
        o.index = toInt(spec, "index", s.target);
      else
        o.serial = s.target;
    }
    for (const auto& [k, v] : s.options) {
      if (k == "registered")
        o.registered = v != "0" && v != "false";
      else
        badOption(spec, k, "is unknown (freenect takes registered=)");
    }
    return std::make_unique<FreenectSource>(o);
  }
  throw InvalidInput(spec +
                     ": not an RGB-D camera (openni2[:URI], FILE.oni, freenect[:N]; `air "
                     "devices` lists them)");
}

std::unique_ptr<ServoPanTilt> openPanTiltDrive(const std::string& spec,
                                               ServoPanTiltOptions options) {
  const Spec s = parse(spec);
  const bool firmata = s.kind == "firmata";
  if (!firmata && s.kind != "maestro")
    throw InvalidInput(spec + ": not a servo board (firmata:PORT or maestro[:SERIAL])");
  options.pan.channel = firmata ? 9 : 0;
  options.tilt.channel = firmata ? 10 : 1;
  for (const auto& [k, v] : s.options) {
    if (k == "pan")
      options.pan.channel = toInt(spec, k, v);
    else if (k == "tilt")
      options.tilt.channel = toInt(spec, k, v);
    else
      badOption(spec, k, "is unknown (servo boards take pan= and tilt=)");
  }
  std::unique_ptr<ServoBus> bus;
  if (firmata) {
    if (s.target.empty()) throw InvalidInput(spec + ": which serial port? firmata:/dev/ttyACM0");
    bus = std::make_unique<FirmataBoard>(s.target);
  } else {
    bus = MaestroBoard::open(s.target);
  }
  return std::make_unique<ServoPanTilt>(std::move(bus), std::move(options));
}

}  // namespace air::dev
