// Machine-readable CSV (RFC 4180 quoting, "\n" line ends, numbers "%.17g", +inf "inf",
// undefined empty): formatting only. Column sets are stable; new columns are only appended.
#pragma once
#include <string>
#include <vector>

#include "reports/table.hpp"

namespace erts::reports {

// One row per trial x metric:
// study,trial_id,cell_id,cell,seed,status,metric,value,wall_s,env_steps,error
std::string trials_csv(const std::string& study, const std::vector<TrialMetric>& rows);

// One row per table entry (row x column group x metric):
// table,group,row,metric,better,n,reached,mean,ci_lo,ci_hi,median,iqm,paper,paper_fit,best,
// baseline,p_improvement,trials,failed
std::string summary_csv(const Table& t);

std::string csv_field(const std::string& s);

}  // namespace erts::reports
