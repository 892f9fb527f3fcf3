#include "reports/csv.hpp"

#include <cmath>
#include <sstream>

#include "reports/format.hpp"

namespace erts::reports {
namespace {
const char* better_word(Better b) {
  switch (b) {
    case Better::higher: return "higher";
    case Better::lower: return "lower";
    case Better::none: return "none";
  }
  return "";
}
const char* fit_word(PaperFit f) {
  switch (f) {
    case PaperFit::inside: return "inside";
    case PaperFit::outside: return "outside";
    case PaperFit::unknown: return "unknown";
    case PaperFit::none: return "";
  }
  return "";
}
}  // namespace

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '"';
    o += c;
  }
  return o + "\"";
}

std::string trials_csv(const std::string& study, const std::vector<TrialMetric>& rows) {
  std::ostringstream o;
  o << "study,trial_id,cell_id,cell,seed,status,metric,value,wall_s,env_steps,error\n";
  for (const TrialMetric& r : rows) {
    const TrialResult& t = *r.trial;
    o << csv_field(study) << ',' << csv_field(t.trial_id) << ',' << csv_field(t.cell_id) << ','
      << csv_field(t.cell) << ',' << t.seed << ',' << csv_field(t.status) << ','
      << csv_field(r.metric) << ',' << exact(r.value) << ',' << exact(t.wall_s) << ','
      << t.env_steps << ',' << csv_field(t.error) << '\n';
  }
  return o.str();
}

std::string summary_csv(const Table& t) {
  std::ostringstream o;
  o << "table,group,row,metric,better,n,reached,mean,ci_lo,ci_hi,median,iqm,paper,paper_fit,best,"
       "baseline,p_improvement,trials,failed\n";
  for (std::size_t ri = 0; ri < t.rows.size(); ++ri)
    for (std::size_t ci = 0; ci < t.columns.size(); ++ci) {
      const Column& c = t.columns[ci];
      const Entry& e = t.entries[ri][ci];
      o << csv_field(t.name) << ',' << csv_field(c.group) << ',' << csv_field(t.rows[ri].label) << ','
        << csv_field(c.key) << ',' << better_word(c.better) << ',' << e.s.n << ',' << e.s.reached
        << ',' << exact(e.s.mean) << ',' << exact(e.s.ci_lo) << ',' << exact(e.s.ci_hi) << ','
        << exact(e.s.median) << ',' << exact(e.s.iqm) << ','
        << (e.has_paper ? exact(e.paper) : "") << ',' << fit_word(e.fit) << ','
        << (e.best ? "1" : "0") << ',' << csv_field(t.baseline) << ',' << exact(e.p_improvement)
        << ',' << t.rows[ri].trials << ',' << t.rows[ri].failed << '\n';
    }
  return o.str();
}

}  // namespace erts::reports
