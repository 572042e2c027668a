#include "config/presets.hpp"

#include <stdexcept>

#include "rockdem/params.hpp"

namespace rockdem::config {

namespace {
using json = nlohmann::json;

/// The reproduction of Kun et al., PRL 112, 065501 (2014), and the default: quasi-static
/// loading in physical time (t_c = the wave crossing time of D0/2, 4.5e-6 strain per t_c) at the
/// largest stable Δt, driven adiabatically (the platen stands still while a burst runs: at a
/// constant rate the bursts of samples larger than N ≈ 2000 merge), ended by the sudden drop: in
/// physical time the rubble between the platens keeps 14–31 % of σ_c after it, so the literal
/// reading's 5 % would only end the run at the strain cap. docs/calibration.md gives the
/// evidence for each value.
json kun2014() {
    return {{"sample", {{"particles", SampleParams{}.particles}}},
            {"loading",
             {{"time_mode", "physical"},
              {"dt", "auto"},
              {"driving", "adiabatic"},
              {"stop_stress_fraction", 0.3},
              {"max_strain", 0.02}}}};
}

/// The paper's numerics read literally: Δt = 0.1 τ0, 1.8e-7 strain per step at a constant rate,
/// t_c = 25 steps, stopped at 5 % of σ_c. The values are the engine's parameter defaults
/// (docs/model.md §10), spelled out so that this preset undoes every field of the default one.
json literal() {
    const LoadingParams l{};
    const AnalysisParams a{};
    return {{"sample", {{"particles", SampleParams{}.particles}}},
            {"loading",
             {{"time_mode", "literal"},
              {"dt", l.dt},
              {"strain_rate_per_step", l.strain_rate_per_step},
              {"driving", "constant"},
              {"stop_stress_fraction", l.stop_stress_fraction},
              {"max_strain", l.max_strain}}},
            {"analysis", {{"tc", a.tc}}}};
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

const char* const kDefaultPreset = "kun2014";

std::vector<std::string> preset_names() { return {"kun2014", "literal"}; }

json preset_fields(const std::string& name) {
    if (name == "kun2014") return kun2014();
    if (name == "literal") return literal();
    return nullptr;
}

json expand_preset(const json& doc, bool default_preset) {
    if (!doc.is_object() || (!default_preset && !doc.contains("preset"))) return doc;
    std::string known;
    for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
    const json name = doc.contains("preset") ? doc["preset"] : json(kDefaultPreset);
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
