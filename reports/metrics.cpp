#include "reports/metrics.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace erts::reports {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct FunctionInfo {
  const char* name;
  Metric::Kind kind;
  bool takes_n;     // leading "N," argument
  bool takes_cond;  // "C op X" instead of "C"
};

constexpr FunctionInfo kFunctions[] = {
    {"peak", Metric::Kind::peak, false, false},
    {"final", Metric::Kind::final, false, false},
    {"mean", Metric::Kind::mean, false, false},
    {"steps_to", Metric::Kind::steps_to, false, true},
    {"count", Metric::Kind::count, false, true},
    {"best_rolling_mean", Metric::Kind::best_rolling_mean, true, false},
    {"steps_to_best_rolling_mean", Metric::Kind::steps_to_best_rolling_mean, true, false},
    {"mean_last", Metric::Kind::mean_last, true, false},
    {"frac_last", Metric::Kind::frac_last, true, true},
    {"episodes_to_best_rolling_mean", Metric::Kind::episodes_to_best_rolling_mean, true, false},
    {"count_rolling_mean", Metric::Kind::count_rolling_mean, true, true},
};

const FunctionInfo& info(Metric::Kind k) {
  for (const auto& f : kFunctions)
    if (f.kind == k) return f;
  throw std::logic_error("metric kind without a name");
}

const char* op_text(Metric::Op op) {
  switch (op) {
    case Metric::Op::gt: return ">";
    case Metric::Op::ge: return ">=";
    case Metric::Op::lt: return "<";
    case Metric::Op::le: return "<=";
  }
  return "?";
}

std::string shortest(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// A recursive-descent parser over one expression; every error says where (1-based character).
class Parser {
 public:
  explicit Parser(const std::string& s) : s_(s) {}

  Metric parse() {
    Metric m;
    skip_ws();
    std::size_t name_at = i_;
    std::string name = identifier("a metric function");
    const FunctionInfo* f = nullptr;
    for (const auto& cand : kFunctions)
      if (name == cand.name) f = &cand;
    if (!f) {
      std::string all;
      for (const auto& cand : kFunctions) all += std::string(all.empty() ? "" : ", ") + cand.name;
      fail(name_at, "unknown function '" + name + "' (expected one of " + all + ")");
    }
    m.kind = f->kind;
    expect('(');
    if (f->takes_n) {
      m.n = positive_int();
      expect(',');
    }
    m.curve = identifier("a curve name");
    if (f->takes_cond) {
      m.op = comparison();
      m.threshold = number();
    }
    expect(')');
    skip_ws();
    if (i_ != s_.size()) fail(i_, "unexpected text after the closing ')'");
    return m;
  }

 private:
  [[noreturn]] void fail(std::size_t at, const std::string& what) const {
    throw std::invalid_argument("metric '" + s_ + "' (character " + std::to_string(at + 1) +
                                "): " + what);
  }
  void skip_ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  void expect(char c) {
    skip_ws();
    if (i_ >= s_.size() || s_[i_] != c)
      fail(i_, std::string("expected '") + c + "'" +
                   (i_ < s_.size() ? std::string(", found '") + s_[i_] + "'" : " at the end"));
    ++i_;
  }
  std::string identifier(const char* what) {
    skip_ws();
    std::size_t b = i_;
    if (i_ < s_.size() && (std::isalpha(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_')) {
      ++i_;
      while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_'))
        ++i_;
    }
    if (b == i_) fail(b, std::string("expected ") + what);
    return s_.substr(b, i_ - b);
  }
  int positive_int() {
    skip_ws();
    std::size_t b = i_;
    while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    int v = 0;
    auto r = std::from_chars(s_.data() + b, s_.data() + i_, v);
    if (b == i_ || r.ec != std::errc() || v <= 0)
      fail(b, "expected a positive integer window N");
    return v;
  }
  Metric::Op comparison() {
    skip_ws();
    if (i_ < s_.size() && (s_[i_] == '>' || s_[i_] == '<')) {
      bool gt = s_[i_] == '>';
      ++i_;
      bool eq = i_ < s_.size() && s_[i_] == '=';
      if (eq) ++i_;
      return gt ? (eq ? Metric::Op::ge : Metric::Op::gt) : (eq ? Metric::Op::le : Metric::Op::lt);
    }
    fail(i_, "expected a comparison (>, >=, <, <=) after the curve name");
  }
  double number() {
    skip_ws();
    std::size_t b = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '.' ||
                              s_[i_] == '-' || s_[i_] == '+' || s_[i_] == '_'))
      ++i_;
    double v = 0;
    auto r = std::from_chars(s_.data() + b, s_.data() + i_, v);
    if (b == i_ || r.ec != std::errc() || r.ptr != s_.data() + i_ || !std::isfinite(v))
      fail(b, "expected a finite number as threshold, found '" + s_.substr(b, i_ - b) + "'");
    return v;
  }

  const std::string& s_;
  std::size_t i_ = 0;
};

}  // namespace

std::string Metric::text() const {
  const FunctionInfo& f = info(kind);
  std::string out = std::string(f.name) + "(";
  if (f.takes_n) out += std::to_string(n) + ", ";
  out += curve;
  if (f.takes_cond) out += std::string(" ") + op_text(op) + " " + shortest(threshold);
  return out + ")";
}

Better Metric::default_better() const {
  switch (kind) {
    case Kind::steps_to: return Better::lower;
    case Kind::final:
    case Kind::steps_to_best_rolling_mean:
    case Kind::episodes_to_best_rolling_mean: return Better::none;
    default: return Better::higher;
  }
}

bool Metric::holds(double y) const {
  switch (op) {
    case Op::gt: return y > threshold;
    case Op::ge: return y >= threshold;
    case Op::lt: return y < threshold;
    case Op::le: return y <= threshold;
  }
  return false;
}

Metric parse_metric(const std::string& expr) { return Parser(expr).parse(); }

std::optional<std::string> validate_metric(const std::string& expr) {
  try {
    parse_metric(expr);
    return std::nullopt;
  } catch (const std::invalid_argument& e) {
    return std::string(e.what());
  }
}

double evaluate(const Metric& m, const TrialLog& log) {
  const Series* s = log.find(m.curve);
  if (!s || s->y.empty()) return kNaN;
  const std::vector<double>& y = s->y;
  const std::size_t n = y.size();
  const std::size_t w = m.n > 0 ? std::min<std::size_t>(static_cast<std::size_t>(m.n), n) : n;
  auto mean_of = [&](std::size_t b, std::size_t e) {
    double sum = 0;
    for (std::size_t i = b; i < e; ++i) sum += y[i];
    return sum / static_cast<double>(e - b);
  };
  switch (m.kind) {
    case Metric::Kind::peak: return *std::max_element(y.begin(), y.end());
    case Metric::Kind::final: return y.back();
    case Metric::Kind::mean: return mean_of(0, n);
    case Metric::Kind::steps_to:
      for (std::size_t i = 0; i < n; ++i)
        if (m.holds(y[i])) return s->x[i];
      return kInf;
    case Metric::Kind::count:
      return static_cast<double>(std::count_if(y.begin(), y.end(), [&](double v) { return m.holds(v); }));
    case Metric::Kind::best_rolling_mean:
    case Metric::Kind::steps_to_best_rolling_mean:
    case Metric::Kind::episodes_to_best_rolling_mean: {
      // Each window's mean summed afresh (not a running sum): exact for the values logged.
      // The first window reaching the best mean gives the x of its last point.
      double best = -kInf;
      std::size_t at = w - 1;
      for (std::size_t b = 0; b + w <= n; ++b) {
        const double v = mean_of(b, b + w);
        if (v > best) {
          best = v;
          at = b + w - 1;
        }
      }
      if (m.kind == Metric::Kind::best_rolling_mean) return best;
      if (best == -kInf) return kNaN;  // no window with a number: undefined
      return m.kind == Metric::Kind::steps_to_best_rolling_mean ? s->x[at] : static_cast<double>(at + 1);
    }
    case Metric::Kind::count_rolling_mean: {
      std::size_t k = 0;
      for (std::size_t b = 0; b + w <= n; ++b) k += m.holds(mean_of(b, b + w)) ? 1 : 0;
      return static_cast<double>(k);
    }
    case Metric::Kind::mean_last: return mean_of(n - w, n);
    case Metric::Kind::frac_last: {
      std::size_t k = 0;
      for (std::size_t i = n - w; i < n; ++i) k += m.holds(y[i]) ? 1 : 0;
      return static_cast<double>(k) / static_cast<double>(w);
    }
  }
  return kNaN;
}

double evaluate(const std::string& expr, const TrialLog& log) {
  return evaluate(parse_metric(expr), log);
}

}  // namespace erts::reports
