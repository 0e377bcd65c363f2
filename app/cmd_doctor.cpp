// air doctor: what the rig needs and what this machine has — cameras, servo board, monitors,
// OpenGL, USB and serial permissions, udev rules, OpenNI2 drivers, resources, rig.yaml — each
// with a one-line fix. Exits 1 when anything is missing or wrong.
#include <filesystem>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "devices/rig_check.hpp"
#include "sim/scene.hpp"

namespace air::app {

namespace {

namespace fs = std::filesystem;

struct DoctorOptions {
  std::string rig = "rig.yaml";
  std::string json;
};

// AIR's udev rules: installed beside the resources, or in the source tree's packaging/.
std::string udevRulesFile() {
  const fs::path res(sim::resourceDir());
  for (const fs::path& p :
       {res / "udev" / "60-air.rules", res.parent_path() / "packaging" / "udev" / "60-air.rules"}) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return fs::weakly_canonical(p, ec).string();
  }
  return "60-air.rules (from AIR's packaging/udev)";
}

int run(const DoctorOptions& o) {
  using dev::CheckStatus;
  const dev::DoctorInputs in = dev::gatherDoctorInputs(o.rig, sim::resourceDir(), udevRulesFile());
  const std::vector<dev::CheckItem> items = dev::judgeRig(in);
  std::cout << "air doctor: the rig and this machine\n";
  int bad = 0;
  nlohmann::json j = nlohmann::json::array();
  for (const dev::CheckItem& i : items) {
    const bool wrong = i.status == CheckStatus::Missing || i.status == CheckStatus::Problem;
    bad += wrong ? 1 : 0;
    std::string tag = std::string("[") + dev::toString(i.status) + "]";
    tag.resize(10, ' ');
    std::cout << "  " << tag << i.name << ": " << i.detail << "\n";
    if (wrong && !i.fix.empty()) std::cout << "            fix: " << i.fix << "\n";
    j.push_back({{"name", i.name},
                 {"status", dev::toString(i.status)},
                 {"detail", i.detail},
                 {"fix", i.fix}});
  }
  writeJson(o.json, {{"checks", j}, {"problems", bad}});
  if (bad == 0) {
    std::cout << "air doctor: everything the rig needs is here\n";
    return 0;
  }
  std::cout.flush();
  std::cerr << "air: doctor: " << bad << (bad == 1 ? " thing needs" : " things need")
            << " attention (each has its fix above)\n";
  return 1;
}

void attach(CLI::App& sub, Action& chosen) {
  auto o = std::make_shared<DoctorOptions>();
  sub.add_option("--rig", o->rig, "The rig calibration to check (default: ./rig.yaml)")
      ->type_name("FILE");
  addJsonOption(sub, o->json);
  sub.callback([o, &chosen] { chosen = [o] { return run(*o); }; });
}

}  // namespace

Command doctorCommand() {
  return {"doctor",
          "Check the rig: cameras, servo board, monitors, OpenGL, permissions, udev rules, "
          "rig.yaml; a one-line fix for each problem",
          attach};
}

}  // namespace air::app
