#include "app/provenance.hpp"

#include "app/reproducible.hpp"
#include "core/sha256.hpp"
#include "core/version.hpp"

namespace noctua::app {

nlohmann::json provenance(const Tool& tool, const nlohmann::json& options, const std::string& options_hash,
                          const std::vector<std::string>& inputs, const std::string& started,
                          double seconds) {
  nlohmann::json in = nlohmann::json::array();
  for (const auto& p : inputs) in.push_back({{"path", p}, {"sha256", sha256_file(p)}});
  nlohmann::json p{{"tool", tool.name()},
                   {"version", kVersion},
                   {"git", kGitRevision},
                   {"options", options},
                   {"options_hash", options_hash},
                   {"inputs", in},
                   {"started", started_stamp(started)}};
  put_measured(p, "seconds", seconds);
  return p;
}

}  // namespace noctua::app
