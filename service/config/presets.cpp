#include "config/presets.hpp"

#include <stdexcept>

namespace rockdem::config {

namespace {
using json = nlohmann::json;

/// The reproduction of Kun et al., PRL 112, 065501 (2014): quasi-static loading in physical
/// time (t_c = the wave crossing time of D0/2, 4.5e-6 strain per t_c) at the largest stable Δt,
/// driven adiabatically (the platen stands still while a burst runs: at a constant rate the
/// bursts of samples larger than N ≈ 2000 merge), ended by the sudden drop: in physical time the
/// rubble between the platens keeps 14–31 % of σ_c after it, so the literal mode's 5 % would only
/// end the run at the strain cap. docs/calibration.md gives the evidence for each value.
json kun2014() {
    return {{"sample", {{"particles", 20000}}},
            {"loading",
             {{"time_mode", "physical"},
              {"dt", "auto"},
              {"driving", "adiabatic"},
              {"stop_stress_fraction", 0.3},
              {"max_strain", 0.02}}}};
}

void merge_into(json& base, const json& over) {
    for (auto it = over.begin(); it != over.end(); ++it) {
        if (it->is_object() && base.contains(it.key()) && base[it.key()].is_object())
            merge_into(base[it.key()], *it);
        else
            base[it.key()] = *it;
    }
}
}  // namespace

std::vector<std::string> preset_names() { return {"kun2014"}; }

json preset_fields(const std::string& name) {
    if (name == "kun2014") return kun2014();
    return nullptr;
}

json expand_preset(const json& doc) {
    if (!doc.is_object() || !doc.contains("preset")) return doc;
    const json& name = doc["preset"];
    std::string known;
    for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
    if (!name.is_string()) throw std::invalid_argument("must be the name of a preset (" + known + ")");
    json fields = preset_fields(name.get<std::string>());
    if (fields.is_null())
        throw std::invalid_argument("unknown preset \"" + name.get<std::string>() + "\" (known: " + known + ")");
    json user = doc;
    user.erase("preset");
    merge_into(fields, user);
    return fields;
}

}  // namespace rockdem::config
