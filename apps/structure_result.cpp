#include "structure_result.hpp"

#include <fstream>
#include <nlohmann/json.hpp>

#include "error.hpp"

namespace stride::cli {
namespace {

using nlohmann::json;

json beta_json(const models::bauer::CouplingParameters& b) {
  return {{"phi0", b.resting_angle}, {"k", b.stiffness}, {"nu", b.exponent}, {"i", b.ratio}};
}

json optimum_json(const studies::StructureOptimum& o) {
  json history = json::array();
  for (const auto& e : o.search.history) {
    json x = json::array();
    for (Eigen::Index j = 0; j < e.x.size(); ++j) x.push_back(e.x(j));
    history.push_back({{"x", x}, {"ct_mean", std::isfinite(e.value) ? json(e.value) : json(nullptr)}});
  }
  return {{"method", o.search.method},
          {"status", analysis::to_string(o.search.status)},
          {"message", o.search.message},
          {"beta", beta_json(o.beta)},
          {"ct_mean", o.at.ct_mean},
          {"estat_mean", o.at.estat_mean},
          {"ct", o.at.ct},
          {"evaluations", o.search.evaluations},
          {"polls", o.search.iterations},
          {"final_mesh", o.search.final_step},
          {"inner_evaluations", o.at.inner_evaluations},
          {"history", history}};
}

}  // namespace

studies::StructureCase parse_structure_case(const std::string& id) {
  studies::StructureCase c;
  const std::size_t dot = id.find(".dJ");
  c.topology = id.substr(0, dot);
  if (dot != std::string::npos) {
    const std::string v = id.substr(dot + 3);
    char* end = nullptr;
    c.joint_damping = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !(c.joint_damping >= 0))
      throw InputError("case '" + one_line(id) + "': expected <row>.dJ<damping>, e.g. ls_ls_lin.dJ8");
  }
  try {
    studies::find_topology(c.topology);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("case '") + one_line(id) + "': " + e.what());
  }
  return c;
}

void write_structure_result(const std::filesystem::path& path, const studies::StructureSearchOptions& o,
                            const studies::StructureSearchResult& r, const StructureProvenance& p) {
  json cases = json::array();
  for (const auto& c : r.cases) {
    json start = json::array();
    for (Eigen::Index j = 0; j < c.start.size(); ++j) start.push_back(c.start(j));
    json free = json::array();
    for (const auto f : studies::find_topology(c.c.topology).free) free.push_back(studies::to_string(f));
    json entry = {{"id", c.c.id()},
                  {"topology", c.c.topology},
                  {"joint_damping", c.c.joint_damping},
                  {"coordinates", free},
                  {"start", start},
                  {"baseline_ct_mean", c.baseline_ct_mean},
                  {"resumed_evaluations", c.resumed},
                  {"start_evaluation_seconds", c.start_seconds},
                  {"pattern", optimum_json(c.pattern)}};
    if (c.nlopt) entry["nlopt"] = optimum_json(*c.nlopt);
    cases.push_back(entry);
  }
  json speeds = o.speeds;
  const json doc = {{"format", "stride-bauer-structure 1"},
                    {"provenance",
                     {{"command", p.command},
                      {"commit", p.commit},
                      {"date", p.date},
                      {"mpi_ranks", p.ranks},
                      {"threads_per_rank", p.threads},
                      {"seconds", p.seconds}}},
                    {"options",
                     {{"degree", o.degree},
                      {"n_theta", o.n_theta},
                      {"speeds", speeds},
                      {"inner_max_evaluations", o.nlp.max_evaluations},
                      {"inner_constraint_tolerance", o.nlp.constraint_tolerance},
                      {"initial_step", o.initial_step},
                      {"mesh_tolerance", o.mesh_tolerance},
                      {"max_evaluations", o.max_evaluations},
                      {"coordinates", "phi0 [rad], k/1000 [kN m/rad], nu, i"}}},
                    {"cases", cases}};
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
    f << doc.dump(1) << "\n";
    if (!f.flush()) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
}

namespace {

models::bauer::CouplingParameters read_beta(const json& j, const studies::StructureTopology& t) {
  models::bauer::CouplingParameters b = t.paper;
  b.resting_angle = j.at("phi0").get<double>();
  b.stiffness = j.at("k").get<double>();
  b.exponent = j.at("nu").get<double>();
  b.ratio = j.at("i").get<double>();
  b.validate();
  return b;
}

double number_or_inf(const json& j) { return j.is_number() ? j.get<double>() : INFINITY; }

}  // namespace

studies::StructureRecord read_structure_result(const std::filesystem::path& path) {
  std::ifstream f(path);
  if (!f)
    throw InputError("structure result " + path.string() + ": cannot be read (run `stride bauer-structure`)");
  studies::StructureRecord r;
  try {
    const json doc = json::parse(f);
    if (doc.at("format") != "stride-bauer-structure 1") throw std::runtime_error("unknown format");
    const json& p = doc.at("provenance");
    r.command = p.at("command").get<std::string>();
    r.commit = p.at("commit").get<std::string>();
    r.date = p.at("date").get<std::string>();
    r.seconds = p.at("seconds").get<double>();
    const json& o = doc.at("options");
    r.degree = o.at("degree").get<int>();
    r.n_theta = o.at("n_theta").get<int>();
    r.mesh_tolerance = o.at("mesh_tolerance").get<double>();
    r.inner_evaluations = o.at("inner_max_evaluations").get<int>();
    for (const json& c : doc.at("cases")) {
      studies::StructureRecordCase rc;
      rc.c = parse_structure_case(c.at("id").get<std::string>());
      r.resumed += c.at("resumed_evaluations").get<int>();
      const auto& t = studies::find_topology(rc.c.topology);
      const json& ps = c.at("pattern");
      rc.beta = read_beta(ps.at("beta"), t);
      rc.ct_mean = number_or_inf(ps.at("ct_mean"));
      rc.baseline_ct_mean = number_or_inf(c.at("baseline_ct_mean"));
      rc.evaluations = ps.at("evaluations").get<int>();
      rc.status = ps.at("status").get<std::string>();
      rc.final_mesh = ps.at("final_mesh").get<double>();
      if (c.contains("nlopt")) {
        const json& n = c.at("nlopt");
        rc.nlopt_beta = read_beta(n.at("beta"), t);
        rc.nlopt_ct_mean = number_or_inf(n.at("ct_mean"));
        rc.nlopt_evaluations = n.at("evaluations").get<int>();
        rc.nlopt_method = n.at("method").get<std::string>();
        rc.nlopt_status = n.at("status").get<std::string>();
      }
      r.cases.push_back(rc);
    }
  } catch (const InputError& e) {
    throw InputError("structure result " + path.string() + ": " + e.what());
  } catch (const std::exception& e) {
    throw InputError("structure result " + path.string() + ": " + one_line(e.what()));
  }
  return r;
}

}  // namespace stride::cli
