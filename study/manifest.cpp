#include "study/manifest.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <memory>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include "core/budget.hpp"
#include "core/error.hpp"
#include "study/design.hpp"

namespace erts::study {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& msg) {
  throw BadInput(where + ": " + msg);
}

std::string mark_where(const std::string& file, const YAML::Mark& m) {
  if (m.is_null()) return "";
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

// YAML text -> Node, from yaml-cpp's parse events: no YAML::Node document is built (a
// 180,000-variant manifest's document alone took ~560 MB). The Nodes, their places and the
// errors are those of converting YAML::Load's document depth-first: a YAML syntax error anywhere
// in the text wins over a conversion error (the first conversion error is kept, and thrown once
// the whole document has parsed); only the first document is read.
//
// YAML anchors and aliases can make a short file expand to billions of values ("billion
// laughs"): building stops with an error past load_limits().max_values values (keys are not
// counted; every value an alias repeats is). An alias inside the value it names (`&a [*a]`)
// is an error too (converting YAML::Load's document recursed until the stack overflowed).
class NodeBuilder : public YAML::EventHandler {
 public:
  NodeBuilder(std::string file, std::string fallback)
      : file_(std::move(file)), fallback_(std::move(fallback)), budget_(load_limits().max_values) {
    root_.where = root_.key_where = fallback_;  // an empty text: Null
  }

  // The document's root (Null for an empty text); throws the first conversion error.
  Node take() {
    if (error_) throw BadInput(*error_);
    return std::move(root_);
  }

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    if (error_) return;
    if (key_expected()) return key_error(mark, "list");  // YAML::Node's IsMap() is false
    Node n = start(mark);
    if (error_) return;
    n.kind = Node::Kind::Null;
    finish(std::move(n), anchor);
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    if (error_) return;
    if (anchor >= anchors_.size() || !anchors_[anchor]) {
      // Registered by the parser (an unknown anchor is its error) but not complete: the alias
      // is inside the value its anchor names.
      return set_error(where_of(mark, fallback_here()),
                       "a YAML alias inside the value its anchor names (the value would contain "
                       "itself)");
    }
    const Node& target = *anchors_[anchor];
    if (key_expected()) {
      if (!target.is_scalar()) return key_error_at(target.where, target.is_map() ? "mapping" : "list");
      return set_key(target.text, target.where.empty() ? frames_.back().node.where : target.where);
    }
    Node copy;
    if (!copy_counted(target, copy)) return;
    copy.key_where = copy.where;
    attach(std::move(copy));
  }
  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                const std::string& value) override {
    if (error_) return;
    if (key_expected()) {
      std::string kw = mark_where(file_, mark);
      if (kw.empty()) kw = frames_.back().node.where;
      if (anchor != YAML::NullAnchor) {  // an anchored key: a scalar Node for later aliases
        Node k;
        k.kind = Node::Kind::Scalar;
        k.text = value;
        k.quoted = tag == "!";
        k.where = k.key_where = kw;
        store_anchor(anchor, k);
      }
      return set_key(value, kw);
    }
    Node n = start(mark);
    if (error_) return;
    n.kind = Node::Kind::Scalar;
    n.text = value;
    n.quoted = tag == "!";
    finish(std::move(n), anchor);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, anchor, Node::Kind::Seq);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(mark, anchor, Node::Kind::Map);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    Node node;
    YAML::anchor_t anchor = YAML::NullAnchor;
    bool have_key = false;  // a mapping's key has been read, its value is next
    std::string key, key_where;
    std::unordered_map<std::string, std::size_t> index;  // key -> entry, past kIndexFrom keys
  };
  // Duplicate keys: a linear scan for small mappings, an index for large ones (a
  // 180,000-entry `variants:` would otherwise compare every key with every other).
  static constexpr std::size_t kIndexFrom = 16;

  bool key_expected() const {
    return !frames_.empty() && frames_.back().node.is_map() && !frames_.back().have_key;
  }
  std::string fallback_here() const {
    if (frames_.empty()) return fallback_;
    const Frame& f = frames_.back();
    return f.node.is_map() ? f.key_where : f.node.where;
  }
  std::string where_of(const YAML::Mark& mark, const std::string& fallback) const {
    std::string w = mark_where(file_, mark);
    return w.empty() ? fallback : w;
  }
  void set_error(const std::string& where, const std::string& msg) {
    if (!error_) error_ = where + ": " + msg;
  }
  void key_error(const YAML::Mark& mark, const char* what) {
    key_error_at(where_of(mark, frames_.back().node.where), what);
  }
  void key_error_at(const std::string& kw, const char* what) {
    set_error(kw, std::string("a key must be a plain name, got a ") + what);
  }
  bool spend(const std::string& where) {
    if (budget_-- == 0) {
      set_error(where, "the manifest expands to more than " +
                           std::to_string(load_limits().max_values) +
                           " values (YAML anchors and aliases repeated inside each other?); "
                           "refusing to expand it");
      return false;
    }
    return true;
  }
  // A new value at `mark`: its place, and one value spent.
  Node start(const YAML::Mark& mark) {
    Node n;
    n.where = where_of(mark, fallback_here());
    n.key_where = n.where;
    spend(n.where);
    return n;
  }
  void set_key(const std::string& key, const std::string& kw) {
    Frame& f = frames_.back();
    const Node* prev = nullptr;
    if (f.node.map.size() < kIndexFrom) {
      prev = f.node.find(key);
    } else {
      if (f.index.empty())
        for (std::size_t i = 0; i < f.node.map.size(); ++i) f.index.emplace(f.node.map[i].first, i);
      if (auto it = f.index.find(key); it != f.index.end()) prev = &f.node.map[it->second].second;
    }
    if (prev) return set_error(kw, "duplicate key '" + key + "' (first at " + prev->key_where + ")");
    f.have_key = true;
    f.key = key;
    f.key_where = kw;
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor, Node::Kind kind) {
    if (error_) return;
    if (key_expected()) return key_error(mark, kind == Node::Kind::Map ? "mapping" : "list");
    Frame f;
    f.node = start(mark);
    if (error_) return;
    f.node.kind = kind;
    f.anchor = anchor;
    frames_.push_back(std::move(f));
  }
  void close() {
    if (error_) return;
    Frame f = std::move(frames_.back());
    frames_.pop_back();
    finish(std::move(f.node), f.anchor);
  }
  void store_anchor(YAML::anchor_t anchor, const Node& n) {
    if (anchor >= anchors_.size()) anchors_.resize(anchor + 1);
    anchors_[anchor] = n;
  }
  void finish(Node n, YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor) store_anchor(anchor, n);
    attach(std::move(n));
  }
  void attach(Node n) {
    if (frames_.empty()) {
      root_ = std::move(n);
      return;
    }
    Frame& f = frames_.back();
    if (f.node.kind == Node::Kind::Seq) {
      f.node.seq.push_back(std::move(n));
      return;
    }
    if (n.is_null()) n.where = f.key_where;  // yaml-cpp gives an empty value no mark of its own
    n.key_where = f.key_where;
    if (!f.index.empty()) f.index.emplace(f.key, f.node.map.size());
    f.node.map.emplace_back(std::move(f.key), std::move(n));
    f.have_key = false;
  }
  // `dst` = `src` repeated by an alias, every value spent as converting it again would.
  bool copy_counted(const Node& src, Node& dst) {
    if (!spend(src.where)) return false;
    dst.kind = src.kind;
    dst.text = src.text;
    dst.quoted = src.quoted;
    dst.where = src.where;
    dst.key_where = src.key_where;
    dst.seq.resize(src.seq.size());
    for (std::size_t i = 0; i < src.seq.size(); ++i)
      if (!copy_counted(src.seq[i], dst.seq[i])) return false;
    dst.map.reserve(src.map.size());
    for (const auto& [k, v] : src.map) {
      dst.map.emplace_back(k, Node{});
      if (!copy_counted(v, dst.map.back().second)) return false;
    }
    return true;
  }

  std::string file_, fallback_;
  std::size_t budget_;
  std::vector<Frame> frames_;
  std::vector<std::optional<Node>> anchors_;
  Node root_;
  std::optional<std::string> error_;
};

// YAML text -> Node; throws YAML::Exception for a syntax error, BadInput for the rest.
Node parse_text(const std::string& text, const std::string& file, const std::string& fallback) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  NodeBuilder builder(file, fallback);
  parser.HandleNextDocument(builder);
  return builder.take();
}

// Give a node (and its children) one origin, for values from the command line.
void set_origin(Node& n, const std::string& where) {
  n.where = n.key_where = where;
  for (auto& [k, v] : n.map) set_origin(v, where);
  for (auto& v : n.seq) set_origin(v, where);
}

std::vector<std::string> split_path(const std::string& path, const std::string& where) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : path) {
    if (c == '.') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  for (const auto& s : out)
    if (s.empty()) fail(where, "bad path '" + path + "': empty segment");
  return out;
}

void deep_merge(Node& dst, const Node& src) {
  if (dst.is_map() && src.is_map()) {
    for (const auto& [k, v] : src.map) {
      Node* d = dst.find(k);
      if (d && d->is_map() && v.is_map())
        deep_merge(*d, v);
      else
        dst.set(k, v);
    }
    return;
  }
  dst = src;
}

// `replay: uniform` is {type: uniform}; `env: CartPole-v1` is {id: CartPole-v1}.
Node component_node(const std::string& role, const Node& v) {
  if (!v.is_scalar()) return v;
  Node m;
  m.kind = Node::Kind::Map;
  m.where = v.where;
  m.key_where = v.key_where;
  Node t = v;
  t.key_where = v.where;
  m.map.emplace_back(std::string(type_key(role)), std::move(t));
  return m;
}

const Node* type_of(const std::string& role, const Node& comp) {
  return comp.is_map() ? comp.find(type_key(role)) : nullptr;
}

void set_path(Node& base, const std::vector<std::string>& path, const Node& value) {
  const std::string& role = path[0];
  Node* comp = base.find(role);
  if (path.size() == 1) {
    if (value.is_null()) {  // `world_model: null` removes the role
      base.erase(role);
      return;
    }
    Node v = component_node(role, value);
    if (!v.is_map())
      fail(v.where, role + ": expected a component mapping {" + std::string(type_key(role)) +
                        ": ..., key: value}, got " + v.describe());
    const Node* new_type = type_of(role, v);
    const Node* old_type = comp ? type_of(role, *comp) : nullptr;
    if (!comp || (new_type && old_type && new_type->text != old_type->text))
      base.set(role, v);  // new component, or a new type: the whole subtree is replaced
    else
      deep_merge(*comp, v);
    return;
  }
  if (!comp) {
    Node m;
    m.kind = Node::Kind::Map;
    m.where = m.key_where = value.key_where;
    base.set(role, m);
    comp = base.find(role);
  }
  if (!comp->is_map())
    fail(value.key_where, "cannot set '" + path[1] + "' inside " + role + ", which is " +
                              comp->describe());
  if (path.size() == 2 && path[1] == type_key(role)) {
    const Node* old_type = type_of(role, *comp);
    if (old_type && value.is_scalar() && old_type->text != value.text) {
      Node m;
      m.kind = Node::Kind::Map;
      m.where = m.key_where = value.key_where;
      m.map.emplace_back(path[1], value);
      *comp = std::move(m);
      return;
    }
  }
  Node* cur = comp;
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    Node* next = cur->find(path[i]);
    if (!next) {
      Node m;
      m.kind = Node::Kind::Map;
      m.where = m.key_where = value.key_where;
      cur->set(path[i], m);
      next = cur->find(path[i]);
    }
    if (!next->is_map())
      fail(value.key_where, "cannot set '" + path[i + 1] + "' inside '" + path[i] + "', which is " +
                                next->describe());
    cur = next;
  }
  Node* last = cur->find(path.back());
  if (last && last->is_map() && value.is_map())
    deep_merge(*last, value);
  else
    cur->set(path.back(), value);
}

// ---------------------------------------------------------------------------------------------
// Files and includes

const std::vector<std::string> kTopKeys = {"study", "title",   "include", "base",  "design",
                                           "seeds", "eval",    "metrics", "report", "slurm"};

std::string read_text(const fs::path& p, const std::string& where, const std::string& what) {
  std::ifstream in(p, std::ios::binary);
  if (!in) fail(where, "cannot read " + what + " '" + p.string() + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<fs::path> include_candidates(const fs::path& including, const std::string& inc) {
  std::vector<fs::path> c;
  fs::path p(inc);
  if (p.is_absolute()) return {p};
  fs::path dir = including.parent_path();
  c.push_back(dir / p);
  // A bare file name (`erts run smoke.yaml` inside manifests/) has an empty parent: the walk
  // starts at the working directory (fs::absolute("") throws).
  for (fs::path d = fs::absolute(dir.empty() ? fs::path(".") : dir); !d.empty(); d = d.parent_path()) {
    if (d.filename() == "manifests") {
      c.push_back(d / p);
      break;
    }
    if (d == d.parent_path()) break;
  }
  c.push_back(fs::path("manifests") / p);
  return c;
}

// Merge a (lower) file's top level into `dst` with `src` on top.
void merge_top(Node& dst, const Node& src) {
  for (const auto& [k, v] : src.map) {
    Node* d = dst.find(k);
    if (k == "base" && d) {
      apply_override(*d, v);
    } else if (k == "base") {
      Node b;
      b.kind = Node::Kind::Map;
      b.where = v.where;
      b.key_where = v.key_where;
      apply_override(b, v);
      dst.set(k, b);
    } else if ((k == "eval" || k == "report" || k == "slurm") && d && d->is_map() && v.is_map()) {
      deep_merge(*d, v);
    } else {
      dst.set(k, v);
    }
  }
}

struct Loader {
  std::vector<fs::path> stack;  // canonical paths of the files being loaded (cycle check)
  std::vector<std::string> stack_names;
  std::vector<std::string> read;
  std::string main_text;

  Node load(const fs::path& file, const std::string& display, const std::string& from) {
    std::string text = read_text(file, from.empty() ? display : from,
                                 from.empty() ? "manifest" : "include");
    if (stack.empty()) main_text = text;
    Node top;
    try {
      top = parse_text(text, display, display + ":1:1");
    } catch (const YAML::Exception& e) {
      std::string w = mark_where(display, e.mark);
      fail(w.empty() ? display : w, "YAML syntax error: " + e.msg);
    }
    if (top.is_null()) fail(display + ":1:1", "empty manifest");
    if (!top.is_map())
      fail(top.where, "a manifest is a mapping (study, base, design, ...), got " + top.describe());
    for (const auto& [k, v] : top.map)
      if (std::find(kTopKeys.begin(), kTopKeys.end(), k) == kTopKeys.end()) {
        std::string msg = "unknown top-level key '" + k + "'";
        if (auto s = did_you_mean(k, kTopKeys)) msg += " (did you mean '" + *s + "'?)";
        msg += "; known:";
        for (const auto& t : kTopKeys) msg += " " + t;
        fail(v.key_where, msg);
      }
    if (const Node* b = top.find("base"); b && !b->is_map())
      fail(b->where, "base: expected a mapping of role -> component, got " + b->describe());

    stack.push_back(fs::weakly_canonical(file));
    stack_names.push_back(display);
    Node merged;
    merged.kind = Node::Kind::Map;
    merged.where = top.where;
    if (const Node* inc = top.find("include")) {
      std::vector<const Node*> list;
      if (inc->is_scalar()) list.push_back(inc);
      else if (inc->kind == Node::Kind::Seq)
        for (const auto& e : inc->seq) list.push_back(&e);
      else if (!inc->is_null())
        fail(inc->where, "include: expected a path or a list of paths, got " + inc->describe());
      for (const Node* e : list) {
        if (!e->is_scalar()) fail(e->where, "include: expected a path, got " + e->describe());
        fs::path found;
        std::string tried;
        for (const auto& c : include_candidates(file, e->text)) {
          tried += (tried.empty() ? "" : ", ") + c.string();
          if (fs::is_regular_file(c)) {
            found = c;
            break;
          }
        }
        if (found.empty())
          fail(e->where, "include '" + e->text + "' not found (looked for " + tried + ")");
        fs::path canon = fs::weakly_canonical(found);
        if (auto it = std::find(stack.begin(), stack.end(), canon); it != stack.end()) {
          std::string chain;
          for (auto i = static_cast<std::size_t>(it - stack.begin()); i < stack.size(); ++i)
            chain += stack_names[i] + " -> ";
          fail(e->where, "include cycle: " + chain + found.string());
        }
        merge_top(merged, load(found, found.string(), e->where));
      }
    }
    top.erase("include");
    merge_top(merged, top);
    stack.pop_back();
    stack_names.pop_back();
    read.push_back(display);
    return merged;
  }
};

// ---------------------------------------------------------------------------------------------
// Top-level blocks

std::vector<std::uint64_t> parse_seeds(const Node& n) {
  std::vector<std::uint64_t> out;
  if (n.is_scalar()) {
    auto c = parse_int(n.text);
    if (!c || *c < 1 || *c > 1000000)
      fail(n.where, "seeds: expected a count >= 1 or a list of seeds, got '" + n.text + "'");
    for (std::int64_t s = 0; s < *c; ++s) out.push_back(static_cast<std::uint64_t>(s));
  } else if (n.kind == Node::Kind::Seq && !n.seq.empty()) {
    std::unordered_set<std::uint64_t> seen;
    for (const auto& e : n.seq) {
      auto s = e.is_scalar() ? parse_int(e.text) : std::nullopt;
      if (!s || *s < 0) fail(e.where, "seeds: a seed is an integer >= 0, got " + e.describe());
      auto u = static_cast<std::uint64_t>(*s);
      if (!seen.insert(u).second) fail(e.where, "seeds: duplicate seed " + e.text);
      out.push_back(u);
    }
  } else {
    fail(n.where, "seeds: expected a count >= 1 or a non-empty list of seeds, got " + n.describe());
  }
  return out;
}

// A flat mapping of scalars as raw parameters (component bodies, eval, budget).
RawParams raw_params(const Node& comp, const std::string& owner, std::string_view skip) {
  RawParams raw;
  for (const auto& [k, v] : comp.map) {
    if (k == skip) continue;
    if (!v.is_scalar())
      fail(v.key_where, owner + "." + k + ": expected a single value, got " + v.describe());
    raw[k] = RawValue{v.text, v.key_where};
  }
  return raw;
}

EvalSpec parse_eval(const Node* n) {
  EvalSpec e;
  if (!n || n->is_null()) return e;
  if (!n->is_map()) fail(n->where, "eval: expected a mapping {every, episodes, policy}, got " + n->describe());
  ParamSet p = ParamSet::parse(eval_schema(), raw_params(*n, "eval", ""), "eval", n->where);
  e.every = p.get_int("every");
  e.episodes = static_cast<int>(p.get_int("episodes"));
  e.greedy = p.get_string("policy") == "greedy";
  return e;
}

// ---------------------------------------------------------------------------------------------
// One cell: resolve, validate, canonicalise

struct Validated {
  TrialConfig config;
  nlohmann::json canonical;
};

// For messages: 0.9, not 0.90000000000000002.
std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

// A role's component config as one string (every field, separated by NULs): the key of RoleMemo.
void config_key(const ComponentConfig& c, std::string& key) {
  key.clear();
  auto put = [&](const std::string& t) {
    key += t;
    key += '\0';
  };
  put(c.type);
  put(c.where);
  for (const auto& [k, v] : c.params) {
    put(k);
    put(v.text);
    put(v.where);
  }
}

// One role's checked component: a pure function of (role, ComponentConfig), so a design's cells
// reuse it where a role is as in an earlier cell (most roles of most cells).
struct RoleCheck {
  ComponentConfig config;
  const ComponentInfo* info = nullptr;
  ParamSet params;
  nlohmann::json canonical;  // {type key: type, param: canonical text, ...}
  std::string hash_text;     // canonical.dump(), without budget.wall_s (see the ids above)
};
struct RoleMemo {
  // role -> config_key -> its check; a role's table is emptied past kMaxPerRole entries (a
  // design where every cell has its own temperature would otherwise keep them all).
  static constexpr std::size_t kMaxPerRole = 1024;
  std::map<std::string, std::unordered_map<std::string, std::shared_ptr<const RoleCheck>>, std::less<>> checks;
  std::string key;  // scratch
};

// partial: the manifest's base, which cells complete: every role present is checked (known role,
// known type, every parameter's name, type and range), but not that the configuration is whole
// nor how its parts compose (a cell may add or replace a role).
// memo: the checked roles of earlier cells (updated); hash_text: set to the text whose hash is the
// cell's id (the canonical JSON without budget.wall_s, as nlohmann's dump() prints it).
Validated validate_cell(const Node& base, const std::string& where, const ComponentRegistry& reg,
                        const envs::EnvRegistry& envs, bool partial = false,
                        RoleMemo* memo = nullptr, std::string* hash_text = nullptr) {
  Validated out;
  std::vector<std::string> roles = reg.roles();
  roles.push_back("env");
  roles.push_back("budget");
  struct Checked {
    std::string role, owner;
    std::shared_ptr<const RoleCheck> check;
    const ComponentInfo* info = nullptr;
    const ParamSet& params() const { return check->params; }
  };
  std::vector<Checked> checked;
  if (hash_text) *hash_text = "{";
  for (const auto& [role, comp] : base.map) {
    if (std::find(roles.begin(), roles.end(), role) == roles.end()) {
      std::string msg = "unknown role '" + role + "'";
      if (auto s = did_you_mean(role, roles)) msg += " (did you mean '" + *s + "'?)";
      fail(comp.key_where, msg + "; roles: " + describe_list(roles));
    }
    if (!comp.is_map())
      fail(comp.where, role + ": expected a component mapping, got " + comp.describe());
    ComponentConfig cc;
    cc.where = comp.key_where;
    const std::string tk(type_key(role));
    if (role != "budget") {
      const Node* t = comp.find(tk);
      if (!t) {
        std::string known = role == "env" ? describe_list(envs.ids()) : describe_list(reg.names(role));
        fail(comp.key_where, role + " needs '" + tk + "' (one of: " + known + ")");
      }
      if (!t->is_scalar()) fail(t->where, role + "." + tk + ": expected a name, got " + t->describe());
      cc.type = t->text;
      cc.where = t->key_where;
    }
    const std::string owner = role == "budget" ? "budget" : role + " " + cc.type;
    cc.params = raw_params(comp, owner, role == "budget" ? "" : tk);
    std::shared_ptr<const RoleCheck> check;
    std::unordered_map<std::string, std::shared_ptr<const RoleCheck>>* table = nullptr;
    if (memo) {
      table = &memo->checks[role];
      config_key(cc, memo->key);
      if (auto it = table->find(memo->key); it != table->end()) check = it->second;
    }
    if (!check) {
      auto rc = std::make_shared<RoleCheck>();
      if (role == "env") {
        if (!envs.has(cc.type)) {
          std::string msg = "unknown env id '" + cc.type + "'";
          if (auto s = did_you_mean(cc.type, envs.ids())) msg += " (did you mean '" + *s + "'?)";
          fail(cc.where, msg + "; known ids: " + describe_list(envs.ids()));
        }
        rc->params = ParamSet::parse(envs.info(cc.type).schema, cc.params, owner, cc.where);
      } else if (role == "budget") {
        rc->params = ParamSet::parse(budget_schema(), cc.params, owner, cc.where);
        if (rc->params.get_int("env_steps") <= 0 && rc->params.get_int("iterations") <= 0)
          fail(cc.where, "budget: set env_steps or iterations (> 0)");
      } else {
        rc->info = &reg.info(role, cc.type, cc.where);
        rc->params = reg.validate(role, cc);
      }
      nlohmann::json j = nlohmann::json::object();
      if (role != "budget") j[tk] = cc.type;
      for (const auto& [k, v] : rc->params.canonical()) j[k] = v;
      if (role == "budget") {
        nlohmann::json h = j;
        h.erase("wall_s");
        rc->hash_text = h.dump();
      } else {
        rc->hash_text = j.dump();
      }
      rc->canonical = std::move(j);
      rc->config = std::move(cc);
      check = std::move(rc);
      if (table) {
        if (table->size() >= RoleMemo::kMaxPerRole) table->clear();
        table->emplace(memo->key, check);
      }
    }
    out.canonical[role] = check->canonical;
    out.config[role] = check->config;
    checked.push_back({role, owner, check, check->info});
  }
  if (hash_text) {
    // nlohmann's dump() of {role: component, ...}: keys in sorted order, no spaces.
    bool first = true;
    for (const auto& role_config : out.config) {
      const std::string& role = role_config.first;
      const auto c = std::find_if(checked.begin(), checked.end(),
                                  [&](const Checked& x) { return x.role == role; });
      *hash_text += (first ? "" : ",") + nlohmann::json(role).dump() + ":" + c->check->hash_text;
      first = false;
    }
    *hash_text += "}";
  }
  if (partial) return out;
  for (const char* r : {"env", "agent", "budget"})
    if (!base.find(r)) fail(where, std::string("the configuration has no ") + r);

  // Composition: every need of a component is provided by another.
  std::vector<ComposedPart> parts;
  for (const auto& c : checked) parts.push_back({c.owner, c.info, &c.params()});
  if (const auto unmet = unmet_need(parts))
    fail(out.config.at(checked[unmet->part].role).where, unmet->message);
  // Roles: each one the agent uses, each one it needs present, each of a type it can take.
  for (const auto& c : checked) {
    if (c.role != "agent" || !c.info) continue;
    std::vector<RoleChoice> present;
    for (const auto& [role, cc] : out.config) present.push_back({role, cc.type});
    if (const auto bad = role_misuse(*c.info, c.params(), present))
      fail(bad->where.empty() ? out.config.at(bad->role).where : bad->where, bad->message);
  }
  // Cross-field: an X_min / X_max pair is an interval.
  for (const auto& c : checked) {
    const auto& can = c.params().canonical();
    for (const auto& [k, v] : can) {
      if (k.size() < 5 || k.compare(k.size() - 4, 4, "_min") != 0) continue;
      std::string hi = k.substr(0, k.size() - 4) + "_max";
      auto h = can.find(hi);
      if (h == can.end()) continue;
      auto lo_v = parse_double(v), hi_v = parse_double(h->second);
      if (lo_v && hi_v && *lo_v > *hi_v) {
        // Point at whichever key the user gave (the later one if both), as the components do.
        std::string w = c.params().was_given(hi) ? c.params().where(hi) : c.params().where(k);
        fail(w.empty() ? out.config.at(c.role).where : w,
             c.owner + ": " + k + " (" + short_number(*lo_v) + ") must not exceed " + hi + " (" +
                 short_number(*hi_v) + ")");
      }
    }
  }
  // Potential-based shaping keeps the optimal policy only with the agent's own discount
  // (Ng, Harada & Russell 1999: F = gamma * phi(s') - phi(s)).
  const Checked* agent = nullptr;
  for (const auto& c : checked)
    if (c.role == "agent") agent = &c;
  for (const auto& c : checked) {
    const auto& can = c.params().canonical();
    auto sg = can.find("shaping_gamma");
    if (sg == can.end() || !agent) continue;
    auto on = can.find("reward_shaping");
    if (on != can.end() && on->second != "true") continue;
    auto g = agent->params().canonical().find("gamma");
    if (g == agent->params().canonical().end()) continue;
    auto sgv = parse_double(sg->second), gv = parse_double(g->second);
    if (sgv && gv && *sgv != *gv) {
      std::string w = c.params().was_given("shaping_gamma") ? c.params().where("shaping_gamma")
                                                          : out.config.at(c.role).where;
      fail(w, c.owner + ".shaping_gamma (" + short_number(*sgv) + ") must equal " + agent->owner +
                  ".gamma (" + short_number(*gv) + ") when reward shaping is on (potential-based "
                  "shaping keeps the optimal policy only with the agent's discount)");
    }
  }
  return out;
}

bool valid_study_name(const std::string& s) {
  if (s.empty() || s[0] == '.' || s[0] == '-') return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
  });
}

}  // namespace

// ---------------------------------------------------------------------------------------------

const Node* Node::find(std::string_view key) const {
  for (const auto& [k, v] : map)
    if (k == key) return &v;
  return nullptr;
}
Node* Node::find(std::string_view key) {
  for (auto& [k, v] : map)
    if (k == key) return &v;
  return nullptr;
}
void Node::set(const std::string& key, Node value) {
  if (Node* n = find(key)) *n = std::move(value);
  else map.emplace_back(key, std::move(value));
}
void Node::erase(std::string_view key) {
  map.erase(std::remove_if(map.begin(), map.end(), [&](const auto& kv) { return kv.first == key; }),
            map.end());
}
std::string Node::describe() const {
  switch (kind) {
    case Kind::Null: return "nothing";
    case Kind::Scalar: return "'" + text + "'";
    case Kind::Map: return "a mapping";
    case Kind::Seq: return "a list";
  }
  return "?";
}

Node parse_yaml(const std::string& text, const std::string& file) {
  try {
    return parse_text(text, file, file + ":1:1");
  } catch (const YAML::Exception& e) {
    std::string w = mark_where(file, e.mark);
    fail(w.empty() ? file : w, "YAML syntax error: " + e.msg);
  }
}

nlohmann::json to_json(const Node& n) {
  switch (n.kind) {
    case Node::Kind::Null: return nullptr;
    case Node::Kind::Scalar: {
      if (n.quoted) return n.text;
      if (auto b = parse_bool(n.text)) return *b;
      if (n.text.find_first_of(".eE") == std::string::npos)
        if (auto i = parse_int(n.text)) return *i;
      if (auto d = parse_double(n.text)) return *d;
      return n.text;
    }
    case Node::Kind::Seq: {
      auto a = nlohmann::json::array();
      for (const auto& e : n.seq) a.push_back(to_json(e));
      return a;
    }
    case Node::Kind::Map: {
      auto o = nlohmann::json::object();
      for (const auto& [k, v] : n.map) o[k] = to_json(v);
      return o;
    }
  }
  return nullptr;
}

void apply_override(Node& base, const Node& override) {
  if (override.is_null()) return;
  if (!override.is_map())
    fail(override.where, "expected a mapping of overrides (path: value), got " + override.describe());
  for (const auto& [key, v] : override.map) set_path(base, split_path(key, v.key_where), v);
}

std::string_view type_key(std::string_view role) { return role == "env" ? "id" : "type"; }

LoadLimits& load_limits() {
  static LoadLimits limits;
  return limits;
}

namespace {
// The value at `path` in a configuration as written (a role's shorthand `replay: uniform` is
// its type); nullptr when the path is not set.
const Node* value_at(const Node& cfg, const std::vector<std::string>& path) {
  const Node* n = cfg.find(path[0]);
  if (!n) return nullptr;
  if (path.size() == 2 && n->is_scalar() && path[1] == type_key(path[0])) return n;
  for (std::size_t i = 1; i < path.size() && n; ++i) n = n->is_map() ? n->find(path[i]) : nullptr;
  return n;
}
}  // namespace

void apply_conditional(Node& cfg, const Node& items) {
  bool matched = false;
  std::string seen;
  for (const auto& item : items.seq) {
    bool ok = true;
    if (const Node* when = item.find("when"))
      for (const auto& [key, want] : when->map) {
        const Node* have = value_at(cfg, split_path(key, want.key_where));
        if (!have || !have->is_scalar() || have->text != want.text) {
          ok = false;
          if (seen.find(key + " is") == std::string::npos)
            seen += (seen.empty() ? "" : ", ") + key + " is " +
                    (have ? (have->is_scalar() ? "'" + have->text + "'" : have->describe()) : "not set");
        }
      }
    if (!ok) continue;
    matched = true;
    apply_override(cfg, *item.find("set"));
  }
  if (!matched)
    fail(items.where, items.text + ": no `when` of this conditional override matches the cell (" + seen + ")");
}

namespace {
// (Designated initialisers of ParamSpec trip -Wmissing-field-initializers on GCC 12.)
ParamSpec spec(std::string name, ParamType type, std::string def, std::optional<double> lo,
               std::string doc, std::vector<std::string> choices = {}) {
  ParamSpec p;
  p.name = std::move(name);
  p.type = type;
  p.def = std::move(def);
  p.lo = lo;
  p.doc = std::move(doc);
  p.choices = std::move(choices);
  return p;
}
}  // namespace

const Schema& eval_schema() {
  static const Schema s = {
      spec("every", ParamType::Int, "500", 0.0, "env steps between evaluation points (0: none)"),
      spec("episodes", ParamType::Int, "10", 1.0, "episodes per evaluation point"),
      spec("policy", ParamType::Enum, "behaviour", std::nullopt,
           "behaviour: the training policy at its current tau; greedy: argmax",
           {"behaviour", "greedy"}),
  };
  return s;
}

LoadedStudy load_study_detailed(const std::string& path, const std::vector<std::string>& sets,
                                std::optional<int> seeds_override,
                                const ComponentRegistry& components,
                                const envs::EnvRegistry& envs, const LoadOptions& options) {
  // Parse --set first: a malformed flag is reported before the manifest is read.
  std::vector<Node> set_overrides;
  for (const auto& s : sets) {
    auto [key, value] = split_assignment(s);
    const std::string where = "--set " + key;
    Node v;
    try {
      v = parse_text(value, where, where);
    } catch (const YAML::Exception& e) {
      fail(where, "bad value '" + value + "': " + e.msg);
    }
    set_origin(v, where);
    split_path(key, where);
    Node ov;
    ov.kind = Node::Kind::Map;
    ov.where = ov.key_where = where;
    ov.map.emplace_back(key, std::move(v));
    set_overrides.push_back(std::move(ov));
  }
  if (seeds_override && *seeds_override < 1)
    throw BadInput("--seeds " + std::to_string(*seeds_override) + ": expected a count >= 1");

  Loader loader;
  Node top = loader.load(fs::path(path), path, "");
  const std::string file_where = path + ":1:1";

  LoadedStudy out;
  StudySpec& spec = out.spec;
  spec.manifest_path = path;
  spec.manifest_text = loader.main_text;
  out.includes = loader.read;

  const Node* name = top.find("study");
  if (!name) fail(file_where, "the manifest needs 'study: <name>'");
  if (!name->is_scalar() || !valid_study_name(name->text))
    fail(name->where, "study: expected a name of letters, digits, '.', '_' and '-' (it names "
                      "out/<study>), got " + name->describe());
  spec.name = name->text;
  if (const Node* t = top.find("title")) {
    if (!t->is_scalar()) fail(t->where, "title: expected text, got " + t->describe());
    spec.title = t->text;
  }
  const Node* base = top.find("base");
  if (!base) fail(file_where, "the manifest needs 'base:' (role -> component)");
  out.base = *base;
  for (const auto& ov : set_overrides) apply_override(out.base, ov);
  // The base is a configuration too: a value every cell overrides (kappa: -1) is still an error.
  validate_cell(out.base, base->key_where, components, envs, /*partial=*/true);

  if (seeds_override) {
    for (int s = 0; s < *seeds_override; ++s) spec.seeds.push_back(static_cast<std::uint64_t>(s));
  } else {
    const Node* seeds = top.find("seeds");
    if (!seeds) fail(file_where, "the manifest needs 'seeds:' (a count, or a list of seeds)");
    spec.seeds = parse_seeds(*seeds);
  }
  spec.eval = parse_eval(top.find("eval"));
  spec.metrics = nlohmann::json::array();
  if (const Node* m = top.find("metrics"); m && !m->is_null()) {
    if (m->kind != Node::Kind::Seq) fail(m->where, "metrics: expected a list, got " + m->describe());
    for (const auto& e : m->seq) {
      if (!e.is_scalar() || e.text.empty())
        fail(e.where, "metrics: expected a metric expression like peak(eval_return), got " + e.describe());
      spec.metrics.push_back(e.text);
    }
  }
  spec.report = nlohmann::json::object();
  if (const Node* r = top.find("report"); r && !r->is_null()) {
    if (!r->is_map()) fail(r->where, "report: expected a mapping, got " + r->describe());
    spec.report = to_json(*r);
  }

  // `slurm:` (sbatch options for --backend slurm): where a study runs, not what it computes, so
  // it enters neither the manifest hash nor any trial id.
  if (const Node* sl = top.find("slurm"); sl && !sl->is_null()) {
    if (!sl->is_map())
      fail(sl->where, "slurm: expected a mapping of sbatch options (partition: ..., time: ...), got " +
                          sl->describe());
    for (const auto& [k, v] : sl->map) {
      if (!v.is_scalar() || v.text.find('\n') != std::string::npos)
        fail(v.where, "slurm." + k + ": expected one line of text, got " + v.describe());
      spec.slurm[k] = v.text;
    }
  }

  const Node* design = top.find("design");
  if (!design) fail(file_where, "the manifest needs 'design:' (variants, full_factorial, fractional_factorial, leave_one_out or grid)");
  std::vector<DesignCell> cells = expand_design(*design);
  if (cells.size() > load_limits().max_trials / spec.seeds.size())
    fail(design->key_where, "the study has " + std::to_string(cells.size()) + " cells x " +
                                std::to_string(spec.seeds.size()) + " seeds, more than " +
                                std::to_string(load_limits().max_trials) +
                                " trials; refusing to expand it");
  {
    DesignNotes notes = design_notes(*design, spec.report);
    spec.design_notes = std::move(notes.lines);
    spec.design_warnings = std::move(notes.warnings);
  }

  std::unordered_map<std::string, std::size_t> seen;  // cell id -> index in spec.cells
  seen.reserve(cells.size());
  spec.cells.reserve(cells.size());
  RoleMemo memo;
  std::string hash_text;
  for (auto& dc : cells) {
    Node cfg = *base;
    for (const auto& ov : dc.overrides)
      if (ov->kind != Node::Kind::Seq) apply_override(cfg, *ov);
    for (const auto& ov : dc.overrides)
      if (ov->kind == Node::Kind::Seq) apply_conditional(cfg, *ov);
    for (const auto& ov : set_overrides) apply_override(cfg, ov);
    Validated v = validate_cell(cfg, base->key_where, components, envs, false, &memo, &hash_text);
    Cell c;
    c.id = hash_hex(hash_text);
    if (auto [it, fresh] = seen.emplace(c.id, spec.cells.size()); !fresh)
      fail(dc.overrides.empty() ? design->key_where : dc.overrides.front()->key_where,
           "cells '" + spec.cells[it->second].label + "' and '" + dc.label +
               "' resolve to the same configuration");
    c.label = std::move(dc.label);
    c.factors = std::move(dc.factors);
    c.config = std::move(v.config);
    c.canonical = std::move(v.canonical);
    if (options.on_cell) options.on_cell(c);
    if (!options.keep_configs) {
      c.config.clear();
      c.canonical = nullptr;
    }
    dc.overrides.clear();
    spec.cells.push_back(std::move(c));
  }
  // wall_s of the resolved base (after --set); cells share it (a study-wide limit).
  if (const Node* b = out.base.find("budget"); b && b->is_map())
    spec.wall_s = ParamSet::parse(budget_schema(), raw_params(*b, "budget", ""), "budget", b->key_where)
                      .get_double("wall_s");

  nlohmann::json h = {{"cells", nlohmann::json::array()}, {"seeds", spec.seeds},
                      {"eval", {spec.eval.every, spec.eval.episodes, spec.eval.greedy}}};
  for (const auto& c : spec.cells) h["cells"].push_back(c.id);
  spec.manifest_hash = hash_hex(h.dump());
  return out;
}

StudySpec load_study(const std::string& path, const std::vector<std::string>& sets,
                     std::optional<int> seeds_override, const ComponentRegistry& components,
                     const envs::EnvRegistry& envs) {
  return load_study_detailed(path, sets, seeds_override, components, envs).spec;
}

}  // namespace erts::study
