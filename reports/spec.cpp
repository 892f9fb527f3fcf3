#include "reports/spec.hpp"

#include <cctype>
#include <limits>
#include <set>

namespace erts::reports {
namespace {

using nlohmann::json;

std::string at(const std::string& path, const std::string& key) { return path + "." + key; }
std::string at(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

void only_keys(const json& obj, const std::string& path, std::initializer_list<const char*> keys) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool known = false;
    std::string all;
    for (const char* k : keys) {
      known = known || it.key() == k;
      all += std::string(all.empty() ? "" : ", ") + k;
    }
    if (!known) throw BadSpec(at(path, it.key()), "unknown key (expected one of " + all + ")");
  }
}

std::string get_string(const json& obj, const char* key, const std::string& path,
                       const std::string& def = "") {
  if (!obj.contains(key)) return def;
  const json& v = obj.at(key);
  if (!v.is_string()) throw BadSpec(at(path, key), "expected a string");
  return v.get<std::string>();
}

std::vector<std::string> get_strings(const json& obj, const char* key, const std::string& path) {
  std::vector<std::string> out;
  if (!obj.contains(key)) return out;
  const json& v = obj.at(key);
  if (!v.is_array()) throw BadSpec(at(path, key), "expected a list of strings");
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_string()) throw BadSpec(at(at(path, key), i), "expected a string");
    out.push_back(v[i].get<std::string>());
  }
  return out;
}

Metric metric_at(const json& v, const std::string& path) {
  if (!v.is_string()) throw BadSpec(path, "expected a metric expression (string)");
  try {
    return parse_metric(v.get<std::string>());
  } catch (const std::invalid_argument& e) {
    throw BadSpec(path, e.what());
  }
}

bool is_file_stem(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

std::string slug(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::isalnum(static_cast<unsigned char>(c))) out += c;
    else if (!out.empty() && out.back() != '_') out += '_';
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

Better better_at(const json& v, const std::string& path) {
  if (v == "higher") return Better::higher;
  if (v == "lower") return Better::lower;
  if (v == "none") return Better::none;
  throw BadSpec(path, "expected higher, lower or none");
}


ColumnSpec column_at(const json& v, const std::string& path) {
  ColumnSpec c;
  const json* mexpr = &v;
  if (v.is_object()) {
    only_keys(v, path, {"metric", "label", "better", "digits"});
    if (!v.contains("metric")) throw BadSpec(path, "a column needs `metric`");
    mexpr = &v.at("metric");
    c.metric = metric_at(*mexpr, at(path, "metric"));
  } else {
    c.metric = metric_at(v, path);
  }
  c.key = c.metric.text();
  c.label = c.key;
  c.better = c.metric.default_better();
  c.digits = default_digits(c.metric);
  if (v.is_object()) {
    c.label = get_string(v, "label", path, c.label);
    if (v.contains("better")) c.better = better_at(v.at("better"), at(path, "better"));
    if (v.contains("digits")) {
      const json& d = v.at("digits");
      if (!d.is_number_integer() || d.get<int>() < 0 || d.get<int>() > 12)
        throw BadSpec(at(path, "digits"), "expected an integer in [0, 12]");
      c.digits = d.get<int>();
    }
  }
  return c;
}

// {row: {metric: value}}: metric keys must parse; with `columns`, they must be one of them.
// Returns the same object with canonical metric keys.
json paper_rows_at(const json& v, const std::string& path, const std::vector<ColumnSpec>* columns) {
  if (!v.is_object()) throw BadSpec(path, "expected a map from row label to {metric: value}");
  json out = json::object();
  for (auto row = v.begin(); row != v.end(); ++row) {
    const std::string rpath = at(path, '"' + row.key() + '"');
    if (!row->is_object()) throw BadSpec(rpath, "expected a map from metric to value");
    for (auto m = row->begin(); m != row->end(); ++m) {
      const std::string mpath = at(rpath, '"' + m.key() + '"');
      Metric metric = metric_at(json(m.key()), mpath);
      if (columns) {
        bool found = false;
        for (const auto& c : *columns) found = found || c.key == metric.text();
        if (!found) throw BadSpec(mpath, "not a column of this table");
      }
      const json& val = m.value();
      if (!(val.is_number() || val.is_null() || val == "never"))
        throw BadSpec(mpath, "expected a number, \"never\" or null");
      out[row.key()][metric.text()] = val;
    }
  }
  return out;
}

json paper_at(const json& v, const std::string& path, bool grouped,
              const std::vector<ColumnSpec>* columns) {
  if (!grouped) return paper_rows_at(v, path, columns);
  if (!v.is_object()) throw BadSpec(path, "expected a map from group to {row: {metric: value}}");
  json out = json::object();
  for (auto g = v.begin(); g != v.end(); ++g)
    out[g.key()] = paper_rows_at(g.value(), at(path, '"' + g.key() + '"'), columns);
  return out;
}

// `where: {factor or config path: level}` of a table or a plot: keep only those trials.
std::map<std::string, std::string> where_at(const json& v, const std::string& path) {
  std::map<std::string, std::string> out;
  if (!v.contains("where")) return out;
  const json& w = v.at("where");
  if (!w.is_object()) throw BadSpec(at(path, "where"), "expected a map {factor: level}");
  for (auto it = w.begin(); it != w.end(); ++it) {
    if (it->is_string()) out[it.key()] = it->get<std::string>();
    else if (it->is_number()) out[it.key()] = it->dump();
    else throw BadSpec(at(at(path, "where"), it.key()), "expected a level (string or number)");
  }
  return out;
}

TableSpec table_at(const json& v, const std::string& path, std::size_t index,
                   const std::vector<Metric>& metrics, const json* report_paper) {
  if (!v.is_object()) throw BadSpec(path, "expected a table {name, title, rows, columns, ...}");
  only_keys(v, path, {"name", "title", "rows", "row_header", "group_by", "cells", "where",
                      "columns", "baseline", "paper"});
  TableSpec t;
  t.name = get_string(v, "name", path, "table" + std::to_string(index + 1));
  if (!is_file_stem(t.name))
    throw BadSpec(at(path, "name"), "a table name is a file stem: letters, digits, _ and -");
  t.title = get_string(v, "title", path, t.name);
  t.rows = get_string(v, "rows", path, "cell");
  t.group_by = get_string(v, "group_by", path);
  t.row_header = get_string(v, "row_header", path, t.rows == "cell" ? "Cell" : t.rows);
  t.cells = get_strings(v, "cells", path);
  t.baseline = get_string(v, "baseline", path);
  t.where = where_at(v, path);
  if (v.contains("columns")) {
    const json& cols = v.at("columns");
    if (!cols.is_array() || cols.empty())
      throw BadSpec(at(path, "columns"), "expected a non-empty list of metrics");
    for (std::size_t i = 0; i < cols.size(); ++i)
      t.columns.push_back(column_at(cols[i], at(at(path, "columns"), i)));
  } else {
    if (metrics.empty()) throw BadSpec(path, "no `columns` and no `metrics:` to default to");
    for (const Metric& m : metrics) t.columns.push_back(column_at(json(m.text()), path));
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < t.columns.size(); ++i)
    if (!seen.insert(t.columns[i].key).second)
      throw BadSpec(at(at(path, "columns"), i), "duplicate column " + t.columns[i].key);
  const bool grouped = !t.group_by.empty();
  if (v.contains("paper")) t.paper = paper_at(v.at("paper"), at(path, "paper"), grouped, &t.columns);
  else if (report_paper) t.paper = *report_paper;
  return t;
}

PlotSpec plot_at(const json& v, const std::string& path) {
  PlotSpec p;
  std::string type;
  json obj = json::object();
  if (v.is_string()) {
    // learning_curve(C) | trace(C) | sweep(METRIC, PARAM)
    const std::string s = v.get<std::string>();
    const auto open = s.find('(');
    const auto close = s.rfind(')');
    if (open == std::string::npos || close == std::string::npos || close < open ||
        s.find_first_not_of(" \t", close + 1) != std::string::npos)
      throw BadSpec(path, "expected learning_curve(C), trace(C) or sweep(METRIC, PARAM), got '" +
                              s + "'");
    auto trim = [](std::string x) {
      const auto b = x.find_first_not_of(" \t");
      const auto e = x.find_last_not_of(" \t");
      return b == std::string::npos ? std::string() : x.substr(b, e - b + 1);
    };
    type = trim(s.substr(0, open));
    const std::string inner = s.substr(open + 1, close - open - 1);
    if (type == "sweep") {
      const auto comma = inner.rfind(',');
      if (comma == std::string::npos) throw BadSpec(path, "sweep needs (METRIC, PARAM)");
      obj["metric"] = trim(inner.substr(0, comma));
      obj["param"] = trim(inner.substr(comma + 1));
    } else {
      obj["curve"] = trim(inner);
    }
  } else if (v.is_object()) {
    only_keys(v, path, {"type", "name", "title", "curve", "beside", "xlabel", "ylabel", "split",
                        "cells", "where", "metric", "param", "log_x", "marker", "x"});
    type = get_string(v, "type", path);
    obj = v;
  } else {
    throw BadSpec(path, "expected a plot: a string like learning_curve(eval_return) or an object");
  }
  if (type == "learning_curve") p.kind = PlotSpec::Kind::learning_curve;
  else if (type == "trace") p.kind = PlotSpec::Kind::trace;
  else if (type == "sweep") p.kind = PlotSpec::Kind::sweep;
  else throw BadSpec(path, "unknown plot type '" + type + "' (expected learning_curve, trace, sweep)");

  p.title = get_string(obj, "title", path);
  p.xlabel = get_string(obj, "xlabel", path);
  p.ylabel = get_string(obj, "ylabel", path);
  p.split = get_string(obj, "split", path);
  p.cells = get_strings(obj, "cells", path);
  p.where = where_at(obj, path);
  if (obj.contains("x")) {
    const std::string x = get_string(obj, "x", path);
    if (p.kind == PlotSpec::Kind::sweep || (x != "episodes" && x != "logged"))
      throw BadSpec(at(path, "x"), "expected episodes or logged (learning_curve and trace only), got '" + x + "'");
    p.x_episodes = x == "episodes";
  }
  if (p.kind == PlotSpec::Kind::sweep) {
    if (!obj.contains("metric")) throw BadSpec(path, "a sweep plot needs `metric`");
    p.metric = metric_at(obj.at("metric"), v.is_object() ? at(path, "metric") : path);
    p.param = get_string(obj, "param", path);
    if (p.param.empty()) throw BadSpec(path, "a sweep plot needs `param` (a factor or config path)");
    if (obj.contains("log_x")) {
      if (!obj.at("log_x").is_boolean()) throw BadSpec(at(path, "log_x"), "expected true or false");
      p.log_x = obj.at("log_x").get<bool>();
    }
    if (obj.contains("marker")) {
      const json& mk = obj.at("marker");
      if (mk.is_number()) p.marker = mk.get<double>();
      else p.marker_metric = metric_at(mk, at(path, "marker"));
    }
    p.name = "sweep_" + slug(p.metric->text()) + "_" + slug(p.param);
  } else {
    p.curve = get_string(obj, "curve", path);
    if (p.curve.empty()) throw BadSpec(path, "a " + type + " plot needs a curve");
    if (!is_file_stem(p.curve)) throw BadSpec(path, "'" + p.curve + "' is not a curve name");
    if (p.kind == PlotSpec::Kind::trace) p.beside = get_string(obj, "beside", path, "signal");
    p.name = type + "_" + p.curve;
  }
  p.name = get_string(obj, "name", path, p.name);
  if (!is_file_stem(p.name))
    throw BadSpec(at(path, "name"), "a plot name is a file stem: letters, digits, _ and -");
  return p;
}

EffectsSpec effects_at(const json& v, const std::vector<Metric>& metrics, const std::string& path) {
  EffectsSpec e;
  if (!v.is_object()) throw BadSpec(path, "expected {metrics, order, ci, resamples, interaction_plots}");
  only_keys(v, path, {"metrics", "order", "ci", "resamples", "interaction_plots", "fractions"});
  if (v.contains("fractions")) {
    const json& fs = v.at("fractions");
    const std::string fp = at(path, "fractions");
    if (!fs.is_array()) throw BadSpec(fp, "expected a list of {name, generators: {F: ABCDE}}");
    for (std::size_t i = 0; i < fs.size(); ++i) {
      const json& f = fs[i];
      const std::string ip = at(fp, i);
      if (!f.is_object()) throw BadSpec(ip, "expected {name, generators: {F: ABCDE}}");
      only_keys(f, ip, {"name", "generators"});
      FractionSpec fr;
      fr.name = get_string(f, "name", ip, "");
      if (fr.name.empty()) throw BadSpec(at(ip, "name"), "a fraction needs a name (its column heading)");
      if (!f.contains("generators") || !f.at("generators").is_object() || f.at("generators").empty())
        throw BadSpec(at(ip, "generators"), "expected {F: ABCDE}: a generated factor's letter and a word of letters");
      for (const auto& [g, w] : f.at("generators").items()) {
        const std::string gp = at(at(ip, "generators"), g);
        auto letters = [](const std::string& t) {
          return !t.empty() && std::all_of(t.begin(), t.end(), [](char c) { return c >= 'A' && c <= 'Z'; });
        };
        if (g.size() != 1 || !letters(g)) throw BadSpec(gp, "a generated factor is one letter (A = the first factor)");
        if (!w.is_string() || w.get<std::string>().size() < 2 || !letters(w.get<std::string>()))
          throw BadSpec(gp, "expected a word of at least two factor letters, e.g. ABCDE");
        fr.generators.emplace_back(g, w.get<std::string>());
      }
      e.fractions.push_back(std::move(fr));
    }
  }
  if (v.contains("metrics")) {
    const json& ms = v.at("metrics");
    if (!ms.is_array() || ms.empty()) throw BadSpec(at(path, "metrics"), "expected a non-empty list of metrics");
    for (std::size_t i = 0; i < ms.size(); ++i) e.metrics.push_back(metric_at(ms[i], at(at(path, "metrics"), i)));
  } else {
    if (metrics.empty()) throw BadSpec(path, "no `metrics` and no manifest `metrics:` to default to");
    e.metrics = metrics;
  }
  auto integer = [&](const char* key, int lo, int hi, int def) {
    if (!v.contains(key)) return def;
    const json& x = v.at(key);
    int n = 0;
    if (x.is_number_integer()) n = x.get<int>();
    else if (x.is_string() && !x.get<std::string>().empty() &&
             x.get<std::string>().find_first_not_of("0123456789") == std::string::npos)
      n = std::stoi(x.get<std::string>());
    else throw BadSpec(at(path, key), "expected an integer");
    if (n < lo || n > hi)
      throw BadSpec(at(path, key), "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return n;
  };
  e.order = integer("order", 1, 3, 2);
  e.resamples = integer("resamples", 100, 100000, 1000);
  e.interaction_plots = integer("interaction_plots", 0, 20, 3);
  const std::string ci = get_string(v, "ci", path, "auto");
  if (ci == "auto") e.ci = EffectsSpec::Ci::automatic;
  else if (ci == "t") e.ci = EffectsSpec::Ci::t;
  else if (ci == "bootstrap") e.ci = EffectsSpec::Ci::bootstrap;
  else throw BadSpec(at(path, "ci"), "expected auto, t or bootstrap");
  return e;
}

}  // namespace

ReportSpec parse_report_spec(const json& metrics, const json& report) {
  ReportSpec spec;
  if (!metrics.is_null()) {
    if (!metrics.is_array()) throw BadSpec("metrics", "expected a list of metric expressions");
    std::set<std::string> seen;
    for (std::size_t i = 0; i < metrics.size(); ++i) {
      Metric m = metric_at(metrics[i], at("metrics", i));
      if (!seen.insert(m.text()).second) throw BadSpec(at("metrics", i), "duplicate metric " + m.text());
      spec.metrics.push_back(m);
    }
  }
  if (!report.is_null() && !report.is_object())
    throw BadSpec("report", "expected a map {baseline, tables, paper, plots}");
  const json r = report.is_null() ? json::object() : report;
  only_keys(r, "report", {"baseline", "tables", "paper", "plots", "effects"});
  if (r.contains("effects")) spec.effects = effects_at(r.at("effects"), spec.metrics, "report.effects");
  spec.baseline = get_string(r, "baseline", "report");

  json report_paper;
  const json* report_paper_ptr = nullptr;
  if (r.contains("paper")) {
    // Shape (grouped or not) is checked per table; here only that metric keys parse.
    const json& p = r.at("paper");
    if (!p.is_object()) throw BadSpec("report.paper", "expected a map");
    bool nested = false;
    for (auto it = p.begin(); it != p.end(); ++it)
      for (auto jt = it->begin(); it->is_object() && jt != it->end(); ++jt)
        nested = nested || jt->is_object();
    report_paper = paper_at(p, "report.paper", nested, nullptr);
    report_paper_ptr = &report_paper;
  }

  if (r.contains("tables")) {
    const json& ts = r.at("tables");
    if (!ts.is_array()) throw BadSpec("report.tables", "expected a list of tables");
    std::set<std::string> names;
    for (std::size_t i = 0; i < ts.size(); ++i) {
      TableSpec t = table_at(ts[i], at("report.tables", i), i, spec.metrics, report_paper_ptr);
      if (!names.insert(t.name).second)
        throw BadSpec(at(at("report.tables", i), "name"), "duplicate table name " + t.name);
      if (t.baseline.empty()) t.baseline = spec.baseline;
      spec.tables.push_back(std::move(t));
    }
  } else if (!spec.metrics.empty()) {
    spec.tables.push_back(table_at(json::object({{"name", "results"}, {"title", "Results"}}),
                                   "report.tables[0]", 0, spec.metrics, report_paper_ptr));
    spec.tables.back().baseline = spec.baseline;
  }

  if (r.contains("plots")) {
    const json& ps = r.at("plots");
    if (!ps.is_array()) throw BadSpec("report.plots", "expected a list of plots");
    std::set<std::string> names;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      PlotSpec p = plot_at(ps[i], at("report.plots", i));
      if (!names.insert(p.name).second)
        throw BadSpec(at("report.plots", i), "duplicate plot name " + p.name + " (set `name`)");
      spec.plots.push_back(std::move(p));
    }
  } else {  // no `plots:` key: the two figures every study has; `plots: []` draws none
    spec.plots.push_back(plot_at(json("learning_curve(eval_return)"), "report.plots[0]"));
    spec.plots.push_back(plot_at(json("trace(tau)"), "report.plots[1]"));
  }
  return spec;
}

std::optional<std::string> validate_report_spec(const json& metrics, const json& report) {
  try {
    parse_report_spec(metrics, report);
    return std::nullopt;
  } catch (const BadSpec& e) {
    return std::string(e.what());
  }
}

std::vector<Metric> trials_csv_metrics(const ReportSpec& spec) {
  std::vector<Metric> all = spec.metrics;
  for (const TableSpec& ts : spec.tables)
    for (const ColumnSpec& c : ts.columns) {
      bool have = false;
      for (const Metric& m : all) have = have || m.text() == c.key;
      if (!have) all.push_back(c.metric);
    }
  return all;
}

int default_digits(const Metric& m) {
  switch (m.kind) {
    case Metric::Kind::steps_to:
    case Metric::Kind::steps_to_best_rolling_mean:
    case Metric::Kind::episodes_to_best_rolling_mean:
    case Metric::Kind::count:
    case Metric::Kind::count_rolling_mean: return 0;
    case Metric::Kind::frac_last: return 2;
    case Metric::Kind::final: return 3;
    default: return 1;
  }
}

}  // namespace erts::reports
