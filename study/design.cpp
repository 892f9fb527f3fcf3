#include "study/design.hpp"

#include <algorithm>
#include <cstdlib>
#include <unordered_set>

#include "core/error.hpp"
#include "study/alias.hpp"

namespace erts::study {
namespace {

const std::vector<std::string> kDesignTypes = {"variants", "full_factorial", "fractional_factorial",
                                               "leave_one_out", "grid"};

[[noreturn]] void fail(const std::string& where, const std::string& msg) {
  throw BadInput(where + ": " + msg);
}

// An override must be a mapping (path -> value), null (no change), or a conditional override:
// a list of {when: {path: value}, set: {path: value}} (`when` optional), applied after the cell's
// plain overrides (study/manifest.hpp).
std::shared_ptr<const Node> as_override(const Node& n, const std::string& what) {
  if (n.is_null()) {
    auto empty = std::make_shared<Node>();
    empty->kind = Node::Kind::Map;
    empty->where = n.where;
    empty->key_where = n.key_where;
    return empty;
  }
  if (n.kind == Node::Kind::Seq) {
    if (n.seq.empty()) fail(n.where, what + ": an empty list of conditional overrides");
    for (const auto& item : n.seq) {
      if (!item.is_map())
        fail(item.where, what + ": a conditional override is {when: {path: value}, set: {path: value}}, got " +
                             item.describe());
      for (const auto& [k, v] : item.map)
        if (k != "when" && k != "set")
          fail(v.key_where, what + ": unknown key '" + k + "' in a conditional override (only 'when' and 'set')");
      const Node* set = item.find("set");
      if (!set || !set->is_map())
        fail(set ? set->where : item.where, what + ": a conditional override needs set: {path: value}");
      if (const Node* when = item.find("when")) {
        if (!when->is_map() || when->map.empty())
          fail(when->where, what + ": when: expected a mapping {path: value}, got " + when->describe());
        for (const auto& [k, v] : when->map)
          if (!v.is_scalar())
            fail(v.where, what + ": when '" + k + "': expected a single value, got " + v.describe());
      }
    }
    auto out = std::make_shared<Node>(n);
    out->text = what;  // names the level in "no `when` matched" messages
    return out;
  }
  if (!n.is_map())
    fail(n.where, what + ": expected a mapping of overrides (path: value) or a list of "
                         "{when: ..., set: ...}, got " + n.describe());
  return std::make_shared<const Node>(n);
}

[[noreturn]] void too_many_cells(const std::string& where, const std::string& count) {
  fail(where, "the design has " + count + " cells, more than " +
                  std::to_string(load_limits().max_cells) + "; refusing to expand it");
}

struct Level {
  std::string label;
  std::shared_ptr<const Node> override;
};
struct Factor {
  std::string name;
  std::string where;
  std::vector<Level> levels;
};

// A grid / full_factorial factor: `path: [v1, v2]` or `name: {levels: {label: override}}`.
Factor parse_factor(const std::string& name, const Node& n) {
  Factor f{name, n.key_where, {}};
  if (n.kind == Node::Kind::Seq) {
    std::unordered_set<std::string> labels;
    for (const auto& v : n.seq) {
      if (!v.is_scalar())
        fail(v.where, "factor '" + name + "': a level of the short form is a single value, got " +
                          v.describe() + " (use {levels: {label: override}} for more)");
      if (!labels.insert(v.text).second)
        fail(v.where, "factor '" + name + "': duplicate level '" + v.text + "'");
      auto ov = std::make_shared<Node>();
      ov->kind = Node::Kind::Map;
      ov->where = v.where;
      ov->key_where = v.where;
      Node value = v;
      value.key_where = v.where;
      ov->map.emplace_back(name, std::move(value));
      f.levels.push_back({v.text, std::move(ov)});
    }
  } else if (n.is_map()) {
    for (const auto& [k, v] : n.map)
      if (k != "levels")
        fail(v.key_where, "factor '" + name + "': unknown key '" + k +
                              "' (a factor is a list of values or {levels: {label: override}})");
    const Node* levels = n.find("levels");
    if (!levels || !levels->is_map())
      fail(n.where, "factor '" + name + "': expected {levels: {label: override}}");
    for (const auto& [label, ov] : levels->map)
      f.levels.push_back({label, as_override(ov, "factor '" + name + "' level '" + label + "'")});
  } else {
    fail(n.where, "factor '" + name + "': expected a list of values or {levels: {label: override}}, got " +
                      n.describe());
  }
  if (f.levels.empty()) fail(n.where, "factor '" + name + "' has no levels");
  return f;
}

std::vector<DesignCell> expand_product(const std::vector<Factor>& factors, const std::string& where) {
  std::size_t n = 1;
  for (const auto& f : factors) {
    if (f.levels.size() > load_limits().max_cells / n) {
      std::string count;
      for (const auto& g : factors) count += (count.empty() ? "" : " x ") + std::to_string(g.levels.size());
      too_many_cells(where, count);
    }
    n *= f.levels.size();
  }
  std::vector<DesignCell> cells(1);
  for (const auto& f : factors) {
    std::vector<DesignCell> next;
    for (const auto& c : cells)
      for (const auto& l : f.levels) {
        DesignCell d = c;
        d.label += (d.label.empty() ? "" : ",") + f.name + "=" + l.label;
        d.factors[f.name] = l.label;
        d.overrides.push_back(l.override);
        next.push_back(std::move(d));
      }
    cells = std::move(next);
  }
  return cells;
}

// A fractional_factorial: two-level factors A, B, ... in listed order, generators
// {generated factor: word of basic factors}. Parsed once for the cells and for the notes.
struct Fractional {
  std::vector<Factor> factors;       // listed order; factor i is letter 'A' + i
  std::vector<int> generated_by;     // per factor: -1 basic, else index into `words`
  std::vector<Word> words;  // per generator: the word W of G = W (basic factors only)
  Fraction fraction;
  bool accept_aliasing = false;
};

// A factor reference in a generator: its letter (A = the first listed factor) or its name.
int factor_index(const std::vector<Factor>& fs, const std::string& ref, const std::string& where) {
  for (std::size_t i = 0; i < fs.size(); ++i)
    if (fs[i].name == ref) return static_cast<int>(i);
  if (ref.size() == 1 && ref[0] >= 'A' && ref[0] < static_cast<char>('A' + fs.size())) return ref[0] - 'A';
  fail(where, "generator: '" + ref + "' is neither a factor name nor a factor letter (A.." +
                  std::string(1, static_cast<char>('A' + fs.size() - 1)) + " in listed order)");
}

Fractional parse_fractional(const Node& design) {
  Fractional fr;
  const Node* items = design.find("factors");
  for (const auto& [name, f] : items->map) {
    fr.factors.push_back(parse_factor(name, f));
    if (fr.factors.back().levels.size() != 2)
      fail(f.key_where, "fractional_factorial factor '" + name + "' needs exactly 2 levels (low, high), got " +
                            std::to_string(fr.factors.back().levels.size()));
  }
  const int k = static_cast<int>(fr.factors.size());
  if (k > 26) fail(items->where, "fractional_factorial: at most 26 factors (letters A..Z)");
  fr.generated_by.assign(fr.factors.size(), -1);
  const Node* gens = design.find("generators");
  if (!gens || !gens->is_map() || gens->map.empty())
    fail(gens ? gens->where : design.where,
         "fractional_factorial needs generators: {F: ABCDE} (generated factor: word of basic factors; "
         "letters A, B, ... are the factors in listed order, or use factor names in a list)");
  std::vector<std::pair<int, std::vector<int>>> raw;
  for (const auto& [g, w] : gens->map) {
    const int gi = factor_index(fr.factors, g, w.key_where);
    if (fr.generated_by[gi] != -1) fail(w.key_where, "factor '" + fr.factors[gi].name + "' is generated twice");
    fr.generated_by[gi] = static_cast<int>(raw.size());
    std::vector<int> letters;
    if (w.kind == Node::Kind::Seq) {
      for (const auto& e : w.seq) {
        if (!e.is_scalar()) fail(e.where, "generator word: expected factor names or letters");
        letters.push_back(factor_index(fr.factors, e.text, e.where));
      }
    } else if (w.is_scalar()) {
      for (char c : w.text)
        if (c != ' ' && c != '*') letters.push_back(factor_index(fr.factors, std::string(1, c), w.where));
    } else {
      fail(w.where, "generator '" + g + "': expected a word of factor letters (ABCDE) or a list of names");
    }
    if (letters.size() < 2)
      fail(w.where, "generator '" + g + "': the word needs at least two basic factors (G = A would make G a copy of A)");
    raw.emplace_back(gi, letters);
  }
  std::vector<Word> defining;
  for (const auto& [gi, letters] : raw) {
    Word w = 0;
    for (int li : letters) {
      if (fr.generated_by[li] != -1)
        fail(gens->find(fr.factors[gi].name) ? gens->find(fr.factors[gi].name)->where : gens->where,
             "generator of '" + fr.factors[gi].name + "' uses '" + fr.factors[li].name +
                 "', itself a generated factor: a word may use basic factors only");
      const Word bit = Word{1} << li;
      if (w & bit) fail(gens->where, "generator of '" + fr.factors[gi].name + "': factor '" + fr.factors[li].name + "' repeats");
      w |= bit;
    }
    fr.words.push_back(w);
    defining.push_back(w | (Word{1} << gi));
  }
  try {
    fr.fraction = make_fraction(k, defining);
  } catch (const std::invalid_argument& e) {
    fail(gens->where, std::string("generators: ") + e.what());
  }
  if (const Node* a = design.find("accept_aliasing")) {
    if (!a->is_scalar() || (a->text != "true" && a->text != "false"))
      fail(a->where, "accept_aliasing: expected true or false");
    fr.accept_aliasing = a->text == "true";
  }
  return fr;
}

std::vector<DesignCell> expand_fractional(const Fractional& fr, const std::string& where) {
  std::vector<Factor> basic;
  std::vector<int> basic_index;
  for (std::size_t i = 0; i < fr.factors.size(); ++i)
    if (fr.generated_by[i] == -1) {
      basic.push_back(fr.factors[i]);
      basic_index.push_back(static_cast<int>(i));
    }
  // Standard order of the basic factors (the first listed varies slowest, as expand_product).
  std::vector<DesignCell> cells;
  const std::size_t nb = basic.size();
  if (nb >= 63 || (std::size_t{1} << nb) > load_limits().max_cells)
    too_many_cells(where, "2^" + std::to_string(nb));
  for (std::size_t run = 0; run < (std::size_t{1} << nb); ++run) {
    std::vector<int> high(fr.factors.size(), 0);  // 0 low (first level), 1 high
    for (std::size_t b = 0; b < nb; ++b) high[basic_index[b]] = (run >> (nb - 1 - b)) & 1;
    for (std::size_t i = 0; i < fr.factors.size(); ++i)
      if (fr.generated_by[i] != -1) {
        // +-1 product: the level is high iff an even number of the word's factors are low.
        int lows = 0;
        for (std::size_t j = 0; j < fr.factors.size(); ++j)
          if ((fr.words[fr.generated_by[i]] >> j) & 1) lows += high[j] == 0;
        high[i] = lows % 2 == 0;
      }
    DesignCell d;
    for (std::size_t i = 0; i < fr.factors.size(); ++i) {
      const Level& l = fr.factors[i].levels[high[i]];
      d.label += (d.label.empty() ? "" : ",") + fr.factors[i].name + "=" + l.label;
      d.factors[fr.factors[i].name] = l.label;
      d.overrides.push_back(l.override);
    }
    cells.push_back(std::move(d));
  }
  return cells;
}

}  // namespace

std::vector<DesignCell> expand_design(const Node& design) {
  if (!design.is_map())
    fail(design.where, "design: expected a mapping {type: variants | full_factorial | "
                       "fractional_factorial | leave_one_out | grid, ...}, got " + design.describe());
  const Node* type = design.find("type");
  if (!type || !type->is_scalar())
    fail(design.where, "design needs a type: variants | full_factorial | fractional_factorial | leave_one_out | grid");
  const std::string& t = type->text;
  if (std::find(kDesignTypes.begin(), kDesignTypes.end(), t) == kDesignTypes.end()) {
    std::string msg = "unknown design type '" + t + "'";
    if (auto s = did_you_mean(t, kDesignTypes)) msg += " (did you mean '" + *s + "'?)";
    fail(type->where, msg + "; known: variants full_factorial fractional_factorial leave_one_out grid");
  }
  const std::string body = t == "variants" ? "variants" : "factors";
  std::vector<std::string> allowed = {"type", body};
  if (t == "fractional_factorial") allowed = {"type", body, "generators", "accept_aliasing"};
  for (const auto& [k, v] : design.map)
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      std::string all;
      for (std::size_t i = 0; i < allowed.size(); ++i)
        all += (i == 0 ? "'" : i + 1 == allowed.size() ? " and '" : ", '") + allowed[i] + "'";
      std::string msg = "design type " + t + " takes " + all + ", not '" + k + "'";
      if (auto s = did_you_mean(k, allowed)) msg += " (did you mean '" + *s + "'?)";
      fail(v.key_where, msg);
    }
  const Node* items = design.find(body);
  if (!items || items->is_null() || (items->is_map() && items->map.empty()))
    fail(items ? items->where : design.where, "empty design: " + t + " needs at least one entry in '" +
                                                  body + "'");
  if (!items->is_map())
    fail(items->where, "design " + body + ": expected a mapping, got " + items->describe());

  std::vector<DesignCell> cells;
  if ((t == "variants" || t == "leave_one_out") &&
      items->map.size() + (t == "leave_one_out") > load_limits().max_cells)
    too_many_cells(items->where, std::to_string(items->map.size() + (t == "leave_one_out")));
  if (t == "variants") {
    cells.reserve(items->map.size());
    for (const auto& [label, ov] : items->map) {
      if (label.empty()) fail(ov.key_where, "a variant needs a non-empty label");
      cells.push_back({label, {}, {as_override(ov, "variant '" + label + "'")}});
    }
  } else if (t == "leave_one_out") {
    DesignCell full{"full", {}, {}};
    std::vector<DesignCell> singles;
    for (const auto& [name, f] : items->map) {
      if (!f.is_map() || !f.find("off"))
        fail(f.where, "leave_one_out factor '" + name + "': expected {off: override}, got " + f.describe());
      for (const auto& [k, v] : f.map)
        if (k != "off")
          fail(v.key_where, "leave_one_out factor '" + name + "': unknown key '" + k + "' (only 'off')");
      full.factors[name] = "on";
      singles.push_back({name + "=off", {}, {as_override(*f.find("off"), "factor '" + name + "' off")}});
      singles.back().factors[name] = "off";
    }
    for (auto& s : singles)
      for (const auto& [name, level] : full.factors) s.factors.emplace(name, level);
    cells.push_back(std::move(full));
    for (auto& s : singles) cells.push_back(std::move(s));
  } else if (t == "fractional_factorial") {
    cells = expand_fractional(parse_fractional(design), items->where);
  } else {
    std::vector<Factor> factors;
    for (const auto& [name, f] : items->map) {
      factors.push_back(parse_factor(name, f));
      if (t == "full_factorial" && factors.back().levels.size() < 2)
        fail(f.key_where, "full_factorial factor '" + name + "' needs at least 2 levels (use grid "
                          "for a single one)");
    }
    cells = expand_product(factors, items->where);
  }
  return cells;
}

DesignNotes design_notes(const Node& design, const nlohmann::json& report) {
  DesignNotes out;
  const Node* type = design.find("type");
  const Node* items = design.find("factors");
  if (!type || !items || !items->is_map()) return out;
  int order = 0;  // 0: the report asks for no effects
  if (report.is_object() && report.contains("effects")) {
    order = 2;
    const auto& e = report.at("effects");
    if (e.is_object() && e.contains("order") && e.at("order").is_number_integer()) order = e.at("order").get<int>();
    if (e.is_object() && e.contains("order") && e.at("order").is_string())
      order = std::atoi(e.at("order").get<std::string>().c_str());
  }
  if (type->text == "leave_one_out") {
    out.lines.push_back("design   leave_one_out: " + std::to_string(items->map.size() + 1) +
                        " cells (the base with every factor on, and each factor off alone)");
    out.lines.push_back("         estimable: each factor's effect against the base only (others on); "
                        "interactions are not estimable from this design");
    return out;
  }
  if (type->text == "full_factorial") {
    std::string dims, names;
    std::size_t cells = 1;
    for (const auto& [name, f] : items->map) {
      const Factor fa = parse_factor(name, f);
      dims += (dims.empty() ? "" : " x ") + std::to_string(fa.levels.size());
      cells *= fa.levels.size();
    }
    out.lines.push_back("design   full_factorial " + dims + " = " + std::to_string(cells) +
                        " cells: every main effect and interaction is estimable (nothing aliased)");
    return out;
  }
  if (type->text != "fractional_factorial") return out;
  const Fractional fr = parse_fractional(design);
  const Fraction& f = fr.fraction;
  const int k = f.k, p = static_cast<int>(f.generators.size());
  out.lines.push_back("design   fractional_factorial 2^(" + std::to_string(k) + "-" + std::to_string(p) +
                      ") = " + std::to_string(f.runs()) + " runs, resolution " + roman(f.resolution));
  std::string letters;
  for (int i = 0; i < k; ++i) {
    const Factor& fa = fr.factors[static_cast<std::size_t>(i)];
    letters += std::string(i ? ", " : "") + static_cast<char>('A' + i) + " = " + fa.name + " (" +
               fa.levels[0].label + " | " + fa.levels[1].label + ")";
  }
  out.lines.push_back("factors  " + letters + "  (low | high)");
  std::string g;
  for (int i = 0; i < k; ++i)
    if (fr.generated_by[static_cast<std::size_t>(i)] != -1)
      g += std::string(g.empty() ? "" : ", ") + static_cast<char>('A' + i) + " = " +
           word_text(fr.words[static_cast<std::size_t>(fr.generated_by[static_cast<std::size_t>(i)])]);
  out.lines.push_back("generators " + g);
  std::string rel = "I";
  for (Word w : f.relation) rel += " = " + word_text(w);
  out.lines.push_back("defining relation " + rel);
  out.lines.push_back("aliases (complete chains of every main effect and two-way interaction):");
  std::vector<Word> shown;
  auto chain_text = [&](Word e) {
    std::string t;
    for (Word a : alias_chain(f, e)) t += (t.empty() ? "" : " = ") + word_text(a);
    return t;
  };
  for (int i = 0; i < k; ++i) out.lines.push_back("  " + chain_text(Word{1} << i));
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j) {
      const Word e = (Word{1} << i) | (Word{1} << j);
      if (std::find(shown.begin(), shown.end(), e) != shown.end()) continue;
      for (Word a : alias_chain(f, e)) shown.push_back(a);
      out.lines.push_back("  " + chain_text(e));
    }
  if (order <= 0) return out;
  // Effects the report asks for: every word of length <= order. Aliased pairs among them.
  std::vector<std::string> clashes;
  auto name_of = [&](Word w) {
    std::string n;
    for (int i = 0; i < k; ++i)
      if (w & (Word{1} << i)) n += (n.empty() ? "" : " x ") + fr.factors[static_cast<std::size_t>(i)].name;
    return word_text(w) + " (" + n + ")";
  };
  std::vector<Word> seen;
  for (Word e = 1; e < (Word{1} << k); ++e) {
    if (word_length(e) > order || std::find(seen.begin(), seen.end(), e) != seen.end()) continue;
    const auto chain = alias_chain(f, e, order);
    for (Word a : chain) seen.push_back(a);
    if (chain.size() < 2) continue;
    std::string c;
    for (Word a : chain) c += (c.empty() ? "" : " = ") + name_of(a);
    clashes.push_back(c);
  }
  if (clashes.empty()) {
    out.lines.push_back("report.effects (order " + std::to_string(order) + "): no two of its effects are aliased "
                        "with each other (higher-order interactions are assumed negligible)");
    return out;
  }
  std::string msg = "the design aliases effects that report.effects (order " + std::to_string(order) +
                    ") asks for: ";
  for (std::size_t i = 0; i < clashes.size(); ++i) msg += (i ? "; " : "") + clashes[i];
  if (!fr.accept_aliasing)
    fail(design.where, msg + " (choose other generators, lower report.effects.order, or set "
                             "accept_aliasing: true in the design to report them as aliased)");
  out.warnings.push_back(msg + " (accepted: accept_aliasing: true; they are reported as aliased)");
  out.lines.push_back("warning: " + out.warnings.back());
  return out;
}

}  // namespace erts::study
