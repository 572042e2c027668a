#include "config/run_config.hpp"

#include "config/presets.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <sstream>

namespace rockdem::config {

namespace {

using nlohmann::json;

std::string describe_range(double lo, bool lo_open, double hi, bool hi_open) {
    std::ostringstream os;
    os << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    return os.str();
}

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

    void number(const char* name, double& out, double lo, bool lo_open, double hi, bool hi_open) {
        const json* v = take(name);
        if (!v) return;
        if (!v->is_number()) return fail(name, std::string("must be a number, got ") + type_name(*v));
        double x = v->get<double>();
        bool ok = std::isfinite(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
        if (!ok) return fail(name, "must be in " + describe_range(lo, lo_open, hi, hi_open) + ", got " + v->dump());
        out = x;
    }

    template <class Int>
    void integer(const char* name, Int& out, int64_t lo, int64_t hi) {
        const json* v = take(name);
        if (!v) return;
        if (!v->is_number_integer() && !(v->is_number_float() && is_integral(v->get<double>())))
            return fail(name, std::string("must be an integer, got ") + (v->is_number() ? v->dump() : type_name(*v)));
        if (v->is_number_unsigned() && v->get<uint64_t>() > static_cast<uint64_t>(hi))
            return fail(name, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + v->dump());
        int64_t x = v->is_number_float() ? static_cast<int64_t>(v->get<double>()) : v->get<int64_t>();
        if (x < lo || x > hi)
            return fail(name, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + v->dump());
        out = static_cast<Int>(x);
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
const std::vector<std::string> kNetworks = {"contact", "delaunay", "regular"};
const std::vector<std::string> kTheories = {"euler-bernoulli", "timoshenko"};
const std::vector<std::string> kTimeModes = {"literal", "physical"};
const std::vector<std::string> kMethods = {"dynamic", "geometric"};
const std::vector<std::string> kWaveSpeeds = {"measured", "affine"};
const std::vector<std::string> kDrivings = {"constant", "adiabatic"};

void read_sample(ObjectReader r, SampleParams& s, const Limits& limits) {
    r.integer("particles", s.particles, 20, limits.max_particles);
    r.number("radius_ratio", s.radius_ratio, 1, false, 100, false);
    r.number("radius_mode", s.radius_mode, 1, false, 100, false);
    r.number("radius_sigma", s.radius_sigma, 0, true, 5, false);
    r.number("density", s.density, 0, true, 1e6, false);
    if (s.radius_mode > s.radius_ratio) r.fail("radius_mode", "must not exceed sample.radius_ratio");
    {
        ObjectReader d = r.object("deposition");
        auto& p = s.deposition;
        d.number("friction", p.friction, 0, false, 10, false);
        d.number("rolling_friction", p.rolling_friction, 0, false, 1, false);
        d.number("gravity", p.gravity, 0, true, 1e-2, false);
        d.number("drag", p.drag, 0, false, 1, false);
        d.integer("batch", p.batch, 1, 100000);
        if (int k = d.choice("method", kMethods); k >= 0) p.method = kMethods[k];
        d.finish();
    }
    if (!limits.allow_sample_files) {
        for (const char* name : {"file", "beams_file"})
            if (r.peek(name)) r.fail(name, "loading sample files is not allowed here");
    }
    r.string("file", s.file);
    r.string("beams_file", s.beams_file);
    if (s.file.empty() != s.beams_file.empty())
        r.fail(s.file.empty() ? "file" : "beams_file", "sample.file and sample.beams_file go together");
    r.finish();
}

void read_beams(ObjectReader r, BeamParams& b) {
    if (int k = r.choice("network", kNetworks); k >= 0) b.network = static_cast<BeamNetwork>(k);
    r.number("gap_tolerance", b.gap_tolerance, 0, false, 10, false);
    r.number("radius_factor", b.radius_factor, 0, true, 2, false);
    r.number("youngs_modulus", b.youngs_modulus, 0, true, 1e6, false);
    r.number("poisson", b.poisson, 0, false, 0.5, true);
    if (int k = r.choice("theory", kTheories); k >= 0) b.theory = static_cast<BeamTheory>(k);
    r.number("eps_th", b.eps_th, 0, true, 1, false);
    r.number("theta_th_deg", b.theta_th_deg, 0, true, 180, false);
    r.boolean("tension_only", b.tension_only);
    r.boolean("theta_includes_twist", b.theta_includes_twist);
    r.number("damping", b.damping, 0, false, 100, false);
    r.finish();
}

void read_contacts(ObjectReader r, ContactParams& c) {
    r.number("youngs_modulus", c.youngs_modulus, 0, true, 1e6, false);
    r.number("poisson", c.poisson, 0, false, 0.5, true);
    r.number("damping", c.damping, 0, false, 1e4, false);
    r.number("friction", c.friction, 0, false, 10, false);
    r.finish();
}

void read_loading(ObjectReader r, LoadingParams& l) {
    const bool dt_given = r.peek("dt") != nullptr;
    if (r.take_auto("dt"))
        l.dt_auto = true;
    else
        r.number("dt", l.dt, 0, true, 10, false);
    r.number("strain_rate_per_step", l.strain_rate_per_step, 0, true, 1e-2, false);
    r.number("clamp_thickness", l.clamp_thickness, 0, true, 1000, false);
    if (r.take_auto("ramp_steps"))
        l.ramp_steps = -1;
    else
        r.integer("ramp_steps", l.ramp_steps, 0, 100000000);
    r.number("stop_stress_fraction", l.stop_stress_fraction, 0, false, 1, true);  // 0: on to max_strain
    r.number("max_strain", l.max_strain, 0, true, 1, false);
    if (int k = r.choice("time_mode", kTimeModes); k >= 0) l.time_mode = static_cast<TimeMode>(k);
    // In physical time Δt is purely numerical (§6.5): unless given, the largest stable one.
    if (l.time_mode == TimeMode::physical && !dt_given) l.dt_auto = true;
    r.number("strain_per_tc", l.strain_per_tc, 0, true, 1e-2, false);
    if (int k = r.choice("wave_speed", kWaveSpeeds); k >= 0) l.wave_speed = static_cast<WaveSpeedSource>(k);
    r.integer("curve_interval", l.curve_interval, 1, 1000000);
    if (int k = r.choice("driving", kDrivings); k >= 0) l.driving = static_cast<Driving>(k);
    r.number("quiet_tc", l.quiet_tc, 1, false, 100, false);
    r.finish();
}

void read_checkpoint(ObjectReader r, CheckpointParams& c) {
    // every_steps: null (or absent) = no step trigger.
    if (const json* v = r.peek("every_steps"); v && v->is_null())
        r.take_null("every_steps");
    else
        r.integer("every_steps", c.every_steps, 1, int64_t{1} << 40);
    r.number("every_seconds", c.every_seconds, 0, false, 1e7, false);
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
    top.integer("seed", c.seed, 0, (int64_t{1} << 53));
    top.integer("threads", c.threads, 0, 256);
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
            a.number("tc", c.analysis.tc, 0, true, 1e12, false);
        if (!tc_given && c.loading.time_mode == TimeMode::physical) c.analysis.tc_auto = true;
        a.finish();
    }
    read_checkpoint(top.object("checkpoint"), c.checkpoint);
    top.finish();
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
        {"beams", {{"network", kNetworks[static_cast<int>(b.network)]}, {"gap_tolerance", b.gap_tolerance},
                   {"radius_factor", b.radius_factor}, {"youngs_modulus", b.youngs_modulus},
                   {"poisson", b.poisson}, {"theory", kTheories[static_cast<int>(b.theory)]},
                   {"eps_th", b.eps_th}, {"theta_th_deg", b.theta_th_deg}, {"tension_only", b.tension_only},
                   {"theta_includes_twist", b.theta_includes_twist}, {"damping", b.damping}}},
        {"contacts", {{"youngs_modulus", k.youngs_modulus}, {"poisson", k.poisson},
                      {"damping", k.damping}, {"friction", k.friction}}},
        {"loading", {{"dt", l.dt_auto ? json("auto") : json(l.dt)},
                     {"strain_rate_per_step", l.strain_rate_per_step},
                     {"clamp_thickness", l.clamp_thickness},
                     {"ramp_steps", l.ramp_steps < 0 ? json("auto") : json(l.ramp_steps)},
                     {"stop_stress_fraction", l.stop_stress_fraction}, {"max_strain", l.max_strain},
                     {"time_mode", kTimeModes[static_cast<int>(l.time_mode)]},
                     {"strain_per_tc", l.strain_per_tc},
                     {"wave_speed", kWaveSpeeds[static_cast<int>(l.wave_speed)]},
                     {"curve_interval", l.curve_interval},
                     {"driving", kDrivings[static_cast<int>(l.driving)]},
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
        {"beams", {{"network", kNetworks[static_cast<int>(c.beams.network)]},
                   {"gap_tolerance", c.beams.gap_tolerance},
                   {"radius_factor", c.beams.radius_factor}}}};
    return key.dump();
}

}  // namespace rockdem::config
