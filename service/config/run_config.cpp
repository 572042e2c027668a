#include "config/run_config.hpp"

#include "config/presets.hpp"
#include "rockdem/config_rules.hpp"
#include "rockdem/enum_names.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

namespace rockdem::config {

namespace {

using nlohmann::json;

const char* type_name(const json& v) {
    if (v.is_null()) return "null";
    if (v.is_boolean()) return "a boolean";
    if (v.is_number()) return "a number";
    if (v.is_string()) return "a string";
    if (v.is_array()) return "an array";
    return "an object";
}

/// Reads the fields of one JSON object into a struct, collecting errors with dotted paths;
/// `finish()` reports every key that no reader asked for.
class ObjectReader {
public:
    ObjectReader(const json* obj, std::string path, std::vector<FieldError>& errors)
        : obj_(obj), path_(std::move(path)), errors_(errors) {}

    /// A number in the range check_run_config holds for this field (config_rules.hpp).
    template <class Num>
    void number(const char* name, Num& out) {
        const json* v = take(name);
        if (!v) return;
        const FieldRange* range = find_field_range(field(name));
        if (!range) throw std::logic_error(field(name) + " has no row in the field ranges");
        if (!v->is_number())
            return fail(name, std::string(range->integer ? "must be an integer, got " : "must be a number, got ") +
                                  type_name(*v));
        if (range->integer && !v->is_number_integer() && !(v->is_number_float() && is_integral(v->get<double>())))
            return fail(name, std::string("must be an integer, got ") + v->dump());
        // An unsigned beyond int64 (or a float) is compared as a double: the bounds are below 2^53.
        const double x = v->get<double>();
        if (!range->admits(x)) return fail(name, "must be in " + range->interval() + ", got " + v->dump());
        out = static_cast<Num>(x);
    }

    void boolean(const char* name, bool& out) {
        const json* v = take(name);
        if (!v) return;
        if (!v->is_boolean()) return fail(name, std::string("must be true or false, got ") + type_name(*v));
        out = v->get<bool>();
    }

    void string(const char* name, std::string& out, std::size_t max_len = 4096) {
        const json* v = take(name);
        if (!v) return;
        if (!v->is_string()) return fail(name, std::string("must be a string, got ") + type_name(*v));
        auto s = v->get<std::string>();
        if (s.empty() || s.size() > max_len) return fail(name, "must be a non-empty string of at most " + std::to_string(max_len) + " characters");
        out = std::move(s);
    }

    /// A string from a fixed set; returns the index of the choice, or -1 when absent/invalid.
    int choice(const char* name, const std::vector<std::string>& options) {
        const json* v = take(name);
        if (!v) return -1;
        std::string all;
        for (const auto& o : options) all += (all.empty() ? "\"" : ", \"") + o + "\"";
        if (v->is_string())
            for (std::size_t k = 0; k < options.size(); ++k)
                if (v->get<std::string>() == options[k]) return static_cast<int>(k);
        fail(name, "must be one of " + all + ", got " + v->dump());
        return -1;
    }

    /// One of an enum's words (rockdem/enum_names.hpp).
    template <class E>
    void choice(const char* name, E& out) {
        const std::vector<std::string> words = enum_names<E>();
        if (int k = choice(name, words); k >= 0) out = static_cast<E>(k);
    }

    /// The value without consuming it, for fields that accept a second type ("auto").
    const json* peek(const char* name) const {
        if (!obj_) return nullptr;
        auto it = obj_->find(name);
        return it == obj_->end() ? nullptr : &*it;
    }
    /// Consumes a field whose value is JSON null.
    void take_null(const char* name) { take(name); }
    /// True (and consumed) when the field is the string "auto".
    bool take_auto(const char* name) {
        const json* v = peek(name);
        if (!v || !v->is_string() || v->get<std::string>() != "auto") return false;
        take(name);
        return true;
    }

    ObjectReader object(const char* name) {
        const json* v = take(name);
        if (v && !v->is_object()) {
            fail(name, std::string("must be an object, got ") + type_name(*v));
            v = nullptr;
        }
        return ObjectReader(v, field(name), errors_);
    }

    void fail(const char* name, std::string message) { errors_.push_back({field(name), std::move(message)}); }

    void finish() {
        if (!obj_) return;
        for (auto it = obj_->begin(); it != obj_->end(); ++it)
            if (!seen_.count(it.key())) errors_.push_back({field(it.key().c_str()), "unknown field"});
    }

private:
    static bool is_integral(double x) { return std::isfinite(x) && std::floor(x) == x && std::fabs(x) < 9.0e15; }

    std::string field(const char* name) const { return path_.empty() ? std::string(name) : path_ + "." + name; }

    const json* take(const char* name) {
        if (!obj_) return nullptr;
        seen_.insert(name);
        auto it = obj_->find(name);
        if (it == obj_->end()) return nullptr;
        return &*it;
    }

    const json* obj_;
    std::string path_;
    std::vector<FieldError>& errors_;
    std::set<std::string> seen_;
};

constexpr double kInf = std::numeric_limits<double>::infinity();
const std::vector<std::string> kMethods = {"dynamic"};

void read_sample(ObjectReader r, SampleParams& s, const Limits& limits) {
    r.number("particles", s.particles);
    if (s.particles > limits.max_particles) {
        const auto lo = static_cast<int64_t>(find_field_range("sample.particles")->lo);
        r.fail("particles", "must be in [" + std::to_string(lo) + ", " + std::to_string(limits.max_particles) +
                                "] here, got " + std::to_string(s.particles));
    }
    r.number("radius_ratio", s.radius_ratio);
    r.number("radius_mode", s.radius_mode);
    r.number("radius_sigma", s.radius_sigma);
    r.number("density", s.density);
    {
        ObjectReader d = r.object("deposition");
        auto& p = s.deposition;
        d.number("friction", p.friction);
        d.number("rolling_friction", p.rolling_friction);
        d.number("gravity", p.gravity);
        d.number("drag", p.drag);
        d.number("batch", p.batch);
        if (int k = d.choice("method", kMethods); k >= 0) p.method = kMethods[k];
        d.finish();
    }
    if (!limits.allow_sample_files) {
        for (const char* name : {"file", "beams_file"})
            if (r.peek(name)) r.fail(name, "loading sample files is not allowed here");
    }
    r.string("file", s.file);
    r.string("beams_file", s.beams_file);
    r.finish();
}

void read_beams(ObjectReader r, BeamParams& b) {
    r.choice("network", b.network);
    r.number("gap_tolerance", b.gap_tolerance);
    r.number("radius_factor", b.radius_factor);
    r.number("youngs_modulus", b.youngs_modulus);
    r.number("poisson", b.poisson);
    r.choice("theory", b.theory);
    r.number("eps_th", b.eps_th);
    r.number("theta_th_deg", b.theta_th_deg);
    r.boolean("tension_only", b.tension_only);
    r.boolean("theta_includes_twist", b.theta_includes_twist);
    r.number("damping", b.damping);
    r.finish();
}

void read_contacts(ObjectReader r, ContactParams& c) {
    r.number("youngs_modulus", c.youngs_modulus);
    r.number("poisson", c.poisson);
    r.number("damping", c.damping);
    r.number("friction", c.friction);
    r.finish();
}

void read_loading(ObjectReader r, LoadingParams& l) {
    const bool dt_given = r.peek("dt") != nullptr;
    if (r.take_auto("dt"))
        l.dt_auto = true;
    else
        r.number("dt", l.dt);
    r.number("dt_factor", l.dt_factor);
    r.number("strain_rate_per_step", l.strain_rate_per_step);
    r.number("clamp_thickness", l.clamp_thickness);
    if (r.take_auto("ramp_steps"))
        l.ramp_steps = -1;
    else
        r.number("ramp_steps", l.ramp_steps);
    r.number("stop_stress_fraction", l.stop_stress_fraction);  // 0: on to max_strain
    r.number("max_strain", l.max_strain);
    r.choice("time_mode", l.time_mode);
    // In physical time Δt is purely numerical (§6.5): unless given, the largest stable one.
    if (l.time_mode == TimeMode::physical && !dt_given) l.dt_auto = true;
    r.number("strain_per_tc", l.strain_per_tc);
    r.choice("wave_speed", l.wave_speed);
    r.number("curve_interval", l.curve_interval);
    r.choice("driving", l.driving);
    r.number("quiet_tc", l.quiet_tc);
    r.finish();
}

void read_checkpoint(ObjectReader r, CheckpointParams& c) {
    // every_steps: null (or absent) = no step trigger.
    if (const json* v = r.peek("every_steps"); v && v->is_null())
        r.take_null("every_steps");
    else {
        // 0 means "no step trigger" in RunConfig; in JSON that is null, so a 0 is a mistake.
        if (const json* v = r.peek("every_steps"); v && v->is_number() && v->get<double>() == 0)
            r.fail("every_steps", "must be in [1, " +
                                      std::to_string(static_cast<int64_t>(find_field_range("checkpoint.every_steps")->hi)) +
                                      "] or null (no step trigger), got 0");
        r.number("every_steps", c.every_steps);
    }
    r.number("every_seconds", c.every_seconds);
    r.finish();
}

}  // namespace

ValidationError::ValidationError(std::vector<FieldError> errs)
    : std::runtime_error([&] {
          std::string m = "invalid configuration:";
          for (const auto& e : errs) m += " " + e.field + ": " + e.message + ";";
          m.pop_back();
          return m;
      }()),
      errors(std::move(errs)) {}

RunConfig parse_run_config(const nlohmann::json& doc, const Limits& limits, Origin origin) {
    std::vector<FieldError> errors;
    RunConfig c;
    if (!doc.is_object()) {
        errors.push_back({"", std::string("the configuration must be a JSON object, got ") + type_name(doc)});
        throw ValidationError(std::move(errors));
    }
    json expanded;
    try {
        expanded = expand_preset(doc, origin == Origin::submitted);
    } catch (const std::invalid_argument& e) {
        errors.push_back({"preset", e.what()});
        throw ValidationError(std::move(errors));
    }
    ObjectReader top(&expanded, "", errors);
    top.number("seed", c.seed);
    top.number("threads", c.threads);
    read_sample(top.object("sample"), c.sample, limits);
    read_beams(top.object("beams"), c.beams);
    read_contacts(top.object("contacts"), c.contacts);
    read_loading(top.object("loading"), c.loading);
    {
        ObjectReader a = top.object("analysis");
        // "auto" = the run's own t_c: the crossing time of D0/2 in physical mode (the default
        // there), the paper's 25 steps in literal mode.
        const bool tc_given = a.peek("tc") != nullptr;
        if (a.take_auto("tc"))
            c.analysis.tc_auto = true;
        else
            a.number("tc", c.analysis.tc);
        if (!tc_given && c.loading.time_mode == TimeMode::physical) c.analysis.tc_auto = true;
        a.finish();
    }
    read_checkpoint(top.object("checkpoint"), c.checkpoint);
    top.finish();
    // The rules between fields, and any range a reader above did not ask for, from the one table;
    // a field already refused is not reported twice.
    for (ConfigIssue& issue : check_run_config(c)) {
        const bool known = std::any_of(errors.begin(), errors.end(), [&](const FieldError& e) { return e.field == issue.field; });
        if (!known) errors.push_back({std::move(issue.field), std::move(issue.message)});
    }
    if (!errors.empty()) throw ValidationError(std::move(errors));
    return c;
}

RunConfig parse_run_config_text(const std::string& text, const Limits& limits, Origin origin) {
    // nlohmann's parser accepts a trailing NUL byte; a document carrying one is not JSON text.
    if (text.find('\0') != std::string::npos) throw SyntaxError("not valid JSON: the text contains a NUL byte");
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        throw SyntaxError(std::string("not valid JSON: ") + e.what());
    }
    return parse_run_config(doc, limits, origin);
}

nlohmann::json to_json(const RunConfig& c) {
    // nlohmann::json sorts object keys, so the dump is a canonical form.
    const auto& s = c.sample;
    const auto& b = c.beams;
    const auto& k = c.contacts;
    const auto& l = c.loading;
    json sample = {
        {"particles", s.particles},       {"radius_ratio", s.radius_ratio},
        {"radius_mode", s.radius_mode},   {"radius_sigma", s.radius_sigma},
        {"density", s.density},
        {"deposition", {{"friction", s.deposition.friction}, {"rolling_friction", s.deposition.rolling_friction},
                        {"gravity", s.deposition.gravity}, {"drag", s.deposition.drag},
                        {"batch", s.deposition.batch}, {"method", s.deposition.method}}}};
    if (!s.file.empty()) {
        sample["file"] = s.file;
        sample["beams_file"] = s.beams_file;
    }
    json doc = {
        {"seed", c.seed},
        {"threads", c.threads},
        {"sample", sample},
        {"beams", {{"network", name_of(b.network)}, {"gap_tolerance", b.gap_tolerance},
                   {"radius_factor", b.radius_factor}, {"youngs_modulus", b.youngs_modulus},
                   {"poisson", b.poisson}, {"theory", name_of(b.theory)},
                   {"eps_th", b.eps_th}, {"theta_th_deg", b.theta_th_deg}, {"tension_only", b.tension_only},
                   {"theta_includes_twist", b.theta_includes_twist}, {"damping", b.damping}}},
        {"contacts", {{"youngs_modulus", k.youngs_modulus}, {"poisson", k.poisson},
                      {"damping", k.damping}, {"friction", k.friction}}},
        {"loading", {{"dt", l.dt_auto ? json("auto") : json(l.dt)},
                     {"dt_factor", l.dt_factor},
                     {"strain_rate_per_step", l.strain_rate_per_step},
                     {"clamp_thickness", l.clamp_thickness},
                     {"ramp_steps", l.ramp_steps < 0 ? json("auto") : json(l.ramp_steps)},
                     {"stop_stress_fraction", l.stop_stress_fraction}, {"max_strain", l.max_strain},
                     {"time_mode", name_of(l.time_mode)},
                     {"strain_per_tc", l.strain_per_tc},
                     {"wave_speed", name_of(l.wave_speed)},
                     {"curve_interval", l.curve_interval},
                     {"driving", name_of(l.driving)},
                     {"quiet_tc", l.quiet_tc}}},
        {"analysis", {{"tc", c.analysis.tc_auto ? json("auto") : json(c.analysis.tc)}}},
        {"checkpoint", {{"every_steps", c.checkpoint.every_steps > 0 ? json(c.checkpoint.every_steps) : json(nullptr)},
                        {"every_seconds", c.checkpoint.every_seconds}}}};
    return doc;
}

std::string sample_key(const RunConfig& c) {
    nlohmann::json key = {
        {"seed", c.seed},
        {"sample", to_json(c)["sample"]},
        {"beams", {{"network", name_of(c.beams.network)},
                   {"gap_tolerance", c.beams.gap_tolerance},
                   {"radius_factor", c.beams.radius_factor}}}};
    return key.dump();
}

}  // namespace rockdem::config
