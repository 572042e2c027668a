#include "jobs/ensemble.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "projection/run_projection.hpp"
#include "jobs/problem.hpp"

namespace rockdem::jobs {

namespace {

constexpr int64_t kMaxSeed = int64_t{1} << 53;  // the configuration's bound on `seed`

/// How a seed list is quoted in a message: its start only (a list may be a megabyte long).
std::string quoted(const std::string& whole) { return "'" + excerpt(whole) + "'"; }

int64_t parse_seed_number(const std::string& text, const std::string& whole) {
    if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || text.size() > 16)
        throw std::invalid_argument(quoted(whole) + ": '" + excerpt(text) + "' is not a seed (an integer >= 0)");
    int64_t v = std::stoll(text);
    if (v > kMaxSeed) throw std::invalid_argument(quoted(whole) + ": seed " + text + " is above 2^53");
    return v;
}

std::invalid_argument too_many(std::size_t at_least, const std::string& whole) {
    return std::invalid_argument(quoted(whole) + " gives " + (at_least > kMaxEnsembleMembers ? "more than " : "") +
                                 std::to_string(std::min(at_least, kMaxEnsembleMembers)) + " seeds; at most " +
                                 std::to_string(kMaxEnsembleMembers) + " members per ensemble");
}

std::vector<int64_t> checked_seeds(std::vector<int64_t> seeds, const std::string& whole) {
    if (seeds.empty()) throw std::invalid_argument("no seeds given (e.g. 1-10 or 1,2,5)");
    if (seeds.size() > kMaxEnsembleMembers) throw too_many(seeds.size(), whole);
    std::set<int64_t> seen;
    for (int64_t s : seeds)
        if (!seen.insert(s).second)
            throw std::invalid_argument(quoted(whole) + ": seed " + std::to_string(s) + " appears twice");
    return seeds;
}

}  // namespace

std::vector<int64_t> parse_seeds(const std::string& text) {
    // Each part is counted before it is expanded, so a list of many ranges stops at the bound
    // instead of expanding them all first.
    std::vector<int64_t> out;
    std::size_t start = 0;
    while (start <= text.size()) {
        std::size_t comma = text.find(',', start);
        std::string part = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        std::size_t dash = part.find('-');
        if (dash == std::string::npos) {
            if (out.size() + 1 > kMaxEnsembleMembers) throw too_many(out.size() + 1, text);
            out.push_back(parse_seed_number(part, text));
        } else {
            int64_t lo = parse_seed_number(part.substr(0, dash), text);
            int64_t hi = parse_seed_number(part.substr(dash + 1), text);
            if (hi < lo) throw std::invalid_argument(quoted(text) + ": the range " + excerpt(part) + " runs backwards");
            const auto count = static_cast<uint64_t>(hi - lo) + 1;
            if (count > kMaxEnsembleMembers - out.size()) throw too_many(out.size() + count, text);
            for (int64_t s = lo; s <= hi; ++s) out.push_back(s);
        }
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return checked_seeds(std::move(out), text);
}

std::vector<int64_t> parse_seeds(const nlohmann::json& value) {
    if (value.is_string()) return parse_seeds(value.get<std::string>());
    if (!value.is_array()) throw std::invalid_argument("must be a list of integers or a text like \"1-10\"");
    if (value.size() > kMaxEnsembleMembers) throw too_many(value.size(), "[" + std::to_string(value.size()) + " seeds]");
    std::vector<int64_t> out;
    for (const auto& v : value) {
        if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<int64_t>() > kMaxSeed)
            throw std::invalid_argument("every seed must be an integer from 0 to 2^53, got " + excerpt(v.dump()));
        out.push_back(v.get<int64_t>());
    }
    return checked_seeds(std::move(out), value.dump());
}

SlurmOptions parse_slurm_options(const nlohmann::json& v, std::vector<config::FieldError>& errors) {
    SlurmOptions o;
    if (!v.is_object()) {
        errors.push_back({"slurm", "must be an object"});
        return o;
    }
    auto text = [&](const char* key, std::optional<std::string>& into) {
        if (!v.contains(key)) return;
        const auto& x = v[key];
        if (!x.is_string() || x.get<std::string>().empty() || x.get<std::string>().find('\n') != std::string::npos)
            errors.push_back({std::string("slurm.") + key, "must be a non-empty text on one line"});
        else
            into = x.get<std::string>();
    };
    static const std::set<std::string> known = {"partition", "account", "time", "qos", "cpus_per_task", "mem",
                                                 "sbatch_args", "work_dir", "rockdem", "signal_seconds"};
    for (const auto& [key, _] : v.items())
        if (!known.count(key)) errors.push_back({"slurm." + key, "unknown field"});
    text("partition", o.partition);
    text("account", o.account);
    text("time", o.time_limit);
    text("qos", o.qos);
    text("mem", o.memory);
    text("work_dir", o.work_dir);
    text("rockdem", o.rockdem);
    if (v.contains("cpus_per_task")) {
        const auto& x = v["cpus_per_task"];
        if (!x.is_number_integer() || x.get<int64_t>() < 1 || x.get<int64_t>() > 1024)
            errors.push_back({"slurm.cpus_per_task", "must be an integer from 1 to 1024"});
        else
            o.cpus_per_task = x.get<int64_t>();
    }
    if (v.contains("signal_seconds")) {
        const auto& x = v["signal_seconds"];
        if (!x.is_number_integer() || x.get<int64_t>() < 0 || x.get<int64_t>() > 65535)
            errors.push_back({"slurm.signal_seconds", "must be an integer from 0 to 65535"});
        else
            o.signal_seconds = x.get<int64_t>();
    }
    if (v.contains("sbatch_args")) {
        const auto& x = v["sbatch_args"];
        bool ok = x.is_array();
        if (ok)
            for (const auto& a : x) ok = ok && a.is_string() && a.get<std::string>().find('\n') == std::string::npos;
        if (!ok) errors.push_back({"slurm.sbatch_args", "must be a list of texts (one sbatch flag each)"});
        else
            for (const auto& a : x) o.extra_args.push_back(a.get<std::string>());
    }
    return o;
}

nlohmann::json to_json(const SlurmOptions& o) {
    auto opt = [](const auto& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); };
    return {{"partition", opt(o.partition)}, {"account", opt(o.account)}, {"time", opt(o.time_limit)},
            {"qos", opt(o.qos)}, {"cpus_per_task", opt(o.cpus_per_task)}, {"mem", opt(o.memory)},
            {"sbatch_args", o.extra_args}, {"work_dir", opt(o.work_dir)}, {"rockdem", opt(o.rockdem)},
            {"signal_seconds", o.signal_seconds}};
}

EnsemblePlan plan_ensemble(nlohmann::json config, const std::vector<int64_t>& seeds, const config::Limits& limits) {
    if (!config.is_object()) throw config::ValidationError(std::vector<config::FieldError>{{"config", "must be a JSON object (a run configuration)"}});
    EnsemblePlan plan;
    std::vector<config::FieldError> errors;
    if (config.contains("slurm")) {
        plan.slurm = parse_slurm_options(config["slurm"], errors);
        config.erase("slurm");
    }
    if (config.contains("seed"))
        errors.push_back({"seed", "an ensemble sets each member's seed from its seeds; leave seed out"});
    if (!errors.empty()) throw config::ValidationError(errors);
    plan.base_config = config;
    plan.seeds = seeds;
    for (std::size_t k = 0; k < seeds.size(); ++k) {
        nlohmann::json member = config;
        member["seed"] = seeds[k];
        const std::string text = member.dump();
        // The configuration's errors are the same for every seed: the first member reports them.
        RunConfig parsed = config::parse_run_config_text(text, limits);
        if (k == 0) plan.tc = parsed.analysis.tc;
        plan.member_configs.push_back(config::to_json(parsed).dump());  // expanded, as a job's
    }
    return plan;
}

std::string member_state(const store::EnsembleRecord& e, const store::EnsembleMemberRecord& m) {
    if (e.executor == store::Executor::local) {
        if (m.job_state) return store::name(*m.job_state);
        return m.run_status ? store::name(*m.run_status) : "unknown";
    }
    if (m.run_id) return "collected";
    if (m.slurm_state) {
        std::string s = *m.slurm_state;
        for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        return s;
    }
    return e.slurm_job_id ? "submitted" : "not submitted";
}

nlohmann::json ensemble_json(const store::EnsembleRecord& e) {
    auto opt = [](const auto& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); };
    nlohmann::json members = nlohmann::json::array();
    nlohmann::json counts = nlohmann::json::object();
    for (const auto& m : e.members) {
        const std::string state = member_state(e, m);
        counts[state] = counts.value(state, 0) + 1;
        nlohmann::json j = {{"index", m.index},
                            {"seed", m.seed},
                            {"state", state},
                            {"job_id", opt(m.job_id)},
                            {"run_id", opt(m.run_id)},
                            {"run_status", m.run_status ? nlohmann::json(store::name(*m.run_status)) : nlohmann::json(nullptr)}};
        if (e.executor == store::Executor::slurm) {
            j["store"] = opt(m.store_path);
            j["slurm_state"] = opt(m.slurm_state);
            j["slurm_restarts"] = opt(m.slurm_restarts);
            j["slurm_checked_at"] = opt(m.slurm_checked_at);
            j["slurm_task"] = e.slurm_job_id ? nlohmann::json(*e.slurm_job_id + "_" + std::to_string(m.index))
                                             : nlohmann::json(nullptr);
        }
        members.push_back(std::move(j));
    }
    nlohmann::json out = {{"id", e.id},
                          {"executor", store::name(e.executor)},
                          {"config", nlohmann::json::parse(e.config_json)},
                          {"seeds", e.seeds},
                          {"tc", e.tc},
                          {"created_at", e.created_at},
                          {"members", members},
                          {"states", counts}};
    if (e.executor == store::Executor::slurm) {
        out["slurm_job_id"] = opt(e.slurm_job_id);
        out["work_dir"] = opt(e.work_dir);
        out["slurm"] = e.slurm_options_json ? nlohmann::json::parse(*e.slurm_options_json) : nlohmann::json(nullptr);
    }
    return out;
}

std::vector<int64_t> finished_member_runs(const store::EnsembleRecord& e) {
    std::vector<int64_t> out;
    for (const auto& m : e.members)
        if (m.run_id && m.run_status == store::RunStatus::succeeded) out.push_back(*m.run_id);
    return out;
}

namespace {

const char* const kQuantities[] = {"size", "energy", "duration", "waiting"};
const char* const kScalings[] = {"energy_vs_size", "duration_vs_size"};

/// A number of the stats answer at `path`, if it is one.
std::optional<double> number_at(const nlohmann::json& j, std::initializer_list<const char*> path) {
    const nlohmann::json* at = &j;
    for (const char* key : path) {
        if (!at->is_object() || !at->contains(key)) return std::nullopt;
        at = &(*at)[key];
    }
    if (!at->is_number()) return std::nullopt;
    double v = at->get<double>();
    return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

/// Mean and sample standard deviation (n − 1) of the values; sd null below two values.
/// `excluded` counts the members whose value was left out as unreliable.
nlohmann::json summary(const std::vector<double>& values, std::size_t excluded = 0) {
    nlohmann::json out = {{"n", values.size()}, {"values", values}, {"mean", nullptr}, {"sd", nullptr}, {"excluded", excluded}};
    if (values.empty()) return out;
    double mean = 0;
    for (double v : values) mean += v;
    mean /= static_cast<double>(values.size());
    out["mean"] = mean;
    if (values.size() >= 2) {
        double ss = 0;
        for (double v : values) ss += (v - mean) * (v - mean);
        out["sd"] = std::sqrt(ss / static_cast<double>(values.size() - 1));
    }
    return out;
}

/// False when the phase's fit of the quantity is marked unreliable (docs/model.md §8.5); a fit
/// without the flag counts as reliable.
bool fit_reliable(const nlohmann::json& phase, const char* quantity) {
    if (!phase.contains(quantity) || !phase[quantity].is_object()) return true;
    const auto& q = phase[quantity];
    if (!q.contains("fit") || !q["fit"].is_object()) return true;
    const auto& fit = q["fit"];
    return !(fit.contains("reliable") && fit["reliable"].is_boolean() && !fit["reliable"].get<bool>());
}

/// The exponents one stats answer gives for a phase (null where there is no fit).
nlohmann::json exponents_of(const nlohmann::json& phase) {
    nlohmann::json out = nlohmann::json::object();
    auto opt = [](std::optional<double> v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
    for (const char* q : kQuantities)
        out[q] = {{"exponent", opt(number_at(phase, {q, "fit", "exponent"}))},
                  {"reliable", fit_reliable(phase, q)},
                  {"alpha", opt(number_at(phase, {q, "power_law", "alpha"}))}};
    for (const char* s : kScalings) out[s] = {{"exponent", opt(number_at(phase, {s, "exponent"}))}};
    return out;
}

}  // namespace

nlohmann::json ensemble_stats(store::Store& store, const store::EnsembleRecord& e, std::optional<double> tc,
                              const analysis::StatsOptions& options) {
    const auto runs = finished_member_runs(e);
    if (runs.empty())
        throw std::invalid_argument("ensemble " + std::to_string(e.id) + " has no finished member in this store yet" +
                                    (e.executor == store::Executor::slurm ? " (rockdem ensemble collect copies them in)" : ""));
    // The pooled answer is exactly `rockdem stats --run a,b,c` (the same function, options and tc).
    nlohmann::json pooled = projection::run_stats(store, runs, tc, options);

    // Each member alone: only the point estimates are used, so no bootstrap.
    analysis::StatsOptions single = options;
    single.bootstrap = 0;
    nlohmann::json members = nlohmann::json::array();
    std::vector<nlohmann::json> member_stats;
    for (const auto& m : e.members) {
        nlohmann::json row = {{"index", m.index}, {"seed", m.seed},
                              {"run_id", m.run_id ? nlohmann::json(*m.run_id) : nlohmann::json(nullptr)},
                              {"state", member_state(e, m)}, {"in_stats", false}};
        if (m.run_id && m.run_status == store::RunStatus::succeeded) {
            const int64_t id[] = {*m.run_id};
            auto stats = projection::run_stats(store, id, tc, single);
            row["in_stats"] = true;
            row["bursts"] = stats["runs"][0]["bursts"];
            row["peak"] = stats["runs"][0]["peak"];
            nlohmann::json exps = nlohmann::json::object();
            for (const auto& p : options.phases)
                exps[p] = stats["phases"].contains(p) && stats["phases"][p].is_object() ? exponents_of(stats["phases"][p])
                                                                                       : nlohmann::json(nullptr);
            row["exponents"] = exps;
            member_stats.push_back(stats);
        }
        members.push_back(std::move(row));
    }

    nlohmann::json spread = nlohmann::json::object();
    for (const auto& p : options.phases) {
        const nlohmann::json& pooled_phase = pooled["phases"].contains(p) ? pooled["phases"][p] : nlohmann::json();
        nlohmann::json block = nlohmann::json::object();
        // `reliability_of`: the quantity whose fit flag decides (the fitted exponent only; the
        // pure power law and the scalings carry no flag). Unreliable members stay out of
        // mean and sd, and are counted.
        auto collect = [&](std::initializer_list<const char*> path, const char* reliability_of = nullptr) {
            std::vector<double> values;
            std::size_t excluded = 0;
            for (const auto& s : member_stats)
                if (s["phases"].contains(p) && s["phases"][p].is_object())
                    if (auto v = number_at(s["phases"][p], path)) {
                        if (reliability_of && !fit_reliable(s["phases"][p], reliability_of))
                            ++excluded;
                        else
                            values.push_back(*v);
                    }
            return summary(values, excluded);
        };
        auto opt = [](std::optional<double> v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
        for (const char* q : kQuantities)
            block[q] = {{"exponent", collect({q, "fit", "exponent"}, q)},
                        {"alpha", collect({q, "power_law", "alpha"})},
                        {"pooled_exponent", opt(number_at(pooled_phase, {q, "fit", "exponent"}))},
                        {"pooled_exponent_err", opt(number_at(pooled_phase, {q, "fit", "exponent_err"}))},
                        {"pooled_reliable", fit_reliable(pooled_phase, q)},
                        {"pooled_alpha", opt(number_at(pooled_phase, {q, "power_law", "alpha"}))}};
        for (const char* s : kScalings)
            block[s] = {{"exponent", collect({s, "exponent"})},
                        {"pooled_exponent", opt(number_at(pooled_phase, {s, "exponent"}))},
                        {"pooled_exponent_err", opt(number_at(pooled_phase, {s, "exponent_err"}))}};
        spread[p] = pooled_phase.is_object() ? block : nlohmann::json(nullptr);
    }
    return {{"ensemble", e.id},
            {"tc", pooled["tc"]},
            {"runs", runs},
            {"members", members},
            {"pooled", pooled},
            {"spread", spread}};
}

}  // namespace rockdem::jobs
