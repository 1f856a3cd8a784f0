// `uwbkit study <name>`: runs one registered study (study.hpp). Studies are long Monte-Carlo
// runs, so they are commands, not unit tests; each takes --seed and shows progress.
#include <algorithm>

#include "command.hpp"
#include "study.hpp"

namespace uwbkit {

std::vector<StudyEntry>& study_registry() {
  static std::vector<StudyEntry> registry;
  return registry;
}

Study::Study(std::string name, std::string description, Setup setup) {
  study_registry().push_back({std::move(name), std::move(description), std::move(setup)});
}

namespace {

const Command kStudy{"study", "Reproduce a thesis table or figure (Monte Carlo, simulation)",
                     [](CLI::App& sub, int& exit_code) {
                       sub.require_subcommand(1);
                       // By family (the name up to its first '-'), each family in its file's
                       // order (the thesis's): registration order across files is static
                       // initialisation order, which the build decides (link order; unity
                       // builds, UWB_UNITY_APP).
                       auto& studies = study_registry();
                       const auto family = [](const StudyEntry& e) { return e.name.substr(0, e.name.find('-')); };
                       std::stable_sort(studies.begin(), studies.end(), [&](const StudyEntry& a, const StudyEntry& b) {
                         return family(a) < family(b);
                       });
                       for (auto& s : studies) {
                         CLI::App* st = sub.add_subcommand(s.name, s.description);
                         s.setup(*st, exit_code);
                       }
                     }};

}  // namespace
}  // namespace uwbkit
