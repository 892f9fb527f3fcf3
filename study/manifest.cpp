#include "study/manifest.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <set>
#include <memory>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include <yaml.h>

#include "core/budget.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "study/canonical.hpp"
#include "study/design.hpp"

namespace erts::study {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& msg) {
  throw BadInput(where + ": " + msg);
}

// A place in the text (0-based, as libyaml counts); `null` where the parser gives none.
struct Mark {
  std::size_t line = 0, column = 0;
  bool null = true;
};
Mark mark_of(const yaml_mark_t& m) { return {m.line, m.column, false}; }

std::string mark_where(const std::string& file, const Mark& m) {
  if (m.null) return "";
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

// A YAML syntax error at `mark` (libyaml's problem and its context, or an alias to no anchor).
struct YamlSyntaxError {
  std::string msg;
  Mark mark;
};

using anchor_t = std::size_t;
constexpr anchor_t kNoAnchor = 0;  // anchors are numbered from 1 in the order they are defined

// YAML text -> Node, from libyaml's parse events: no document tree is built (a 180,000-variant
// manifest's yaml-cpp document alone took ~560 MB, and yaml-cpp's scanner 10x libyaml's time).
// A YAML syntax error anywhere in the first document wins over a conversion error (the first
// conversion error is kept, and thrown once the document has parsed); only the first document
// is read. As YAML's core schema: an untagged plain `~`, `null`, `Null`, `NULL` or empty value is
// null; a quoted or block scalar without a tag (or tagged `!`) is `quoted` (always a string).
//
// YAML anchors and aliases can make a short file expand to billions of values ("billion
// laughs"): building stops with an error past load_limits().max_values values (keys are not
// counted; every value an alias repeats is). An alias inside the value it names (`&a [*a]`)
// is an error too, and so is nesting deeper than kMaxDepth (the Nodes are freed recursively).
class NodeBuilder {
 public:
  static constexpr std::size_t kMaxDepth = 512;

  NodeBuilder(std::string file, std::string fallback)
      : file_(std::move(file)), fallback_(std::move(fallback)), budget_(load_limits().max_values) {
    root_.where = root_.key_where = fallback_;  // an empty text: Null
    anchors_.emplace_back();  // kNoAnchor
  }

  // The document's root (Null for an empty text); throws the first conversion error.
  Node take() {
    if (error_) throw BadInput(*error_);
    return std::move(root_);
  }

  // Runs libyaml over `text`; throws YamlSyntaxError for a syntax error.
  void parse(const std::string& text) {
    struct Parser {
      yaml_parser_t p;
      Parser() { yaml_parser_initialize(&p); }
      ~Parser() { yaml_parser_delete(&p); }
    } parser;
    yaml_parser_set_input_string(&parser.p, reinterpret_cast<const unsigned char*>(text.data()),
                                 text.size());
    for (;;) {
      yaml_event_t ev;
      if (!yaml_parser_parse(&parser.p, &ev)) {
        const yaml_parser_t& p = parser.p;
        std::string msg = p.problem ? p.problem : "malformed YAML";
        if (p.context) {
          msg = std::string(p.context) + ": " + msg;
          if (p.context_mark.line != p.problem_mark.line || p.context_mark.column != p.problem_mark.column)
            msg += " (it starts at line " + std::to_string(p.context_mark.line + 1) + ", column " +
                   std::to_string(p.context_mark.column + 1) + ")";
        }
        throw YamlSyntaxError{msg, mark_of(p.problem_mark)};
      }
      struct Event {
        yaml_event_t& e;
        ~Event() { yaml_event_delete(&e); }
      } guard{ev};
      switch (ev.type) {
        case YAML_DOCUMENT_END_EVENT:
        case YAML_STREAM_END_EVENT:
          return;  // only the first document is read
        case YAML_ALIAS_EVENT:
          on_alias(mark_of(ev.start_mark), text_of(ev.data.alias.anchor));
          break;
        case YAML_SCALAR_EVENT: {
          const auto& sc = ev.data.scalar;
          const std::string_view tag = text_of(sc.tag);
          std::string value(reinterpret_cast<const char*>(sc.value), sc.length);
          const bool plain = sc.style == YAML_PLAIN_SCALAR_STYLE;
          if (plain && sc.tag == nullptr &&
              (value.empty() || value == "~" || value == "null" || value == "Null" || value == "NULL")) {
            // An empty value is no token of its own: no place (its key's, or its list's).
            const Mark m = value.empty() ? Mark{} : mark_of(ev.start_mark);
            on_null(m, define(text_of(sc.anchor), m));
          } else {
            const bool quoted = sc.tag ? tag == "!" : !plain;
            on_scalar(mark_of(ev.start_mark), quoted, text_of(sc.anchor), std::move(value));
          }
          break;
        }
        case YAML_SEQUENCE_START_EVENT:
          open(mark_of(ev.start_mark), text_of(ev.data.sequence_start.anchor), Node::Kind::Seq);
          break;
        case YAML_MAPPING_START_EVENT:
          open(mark_of(ev.start_mark), text_of(ev.data.mapping_start.anchor), Node::Kind::Map);
          break;
        case YAML_SEQUENCE_END_EVENT:
        case YAML_MAPPING_END_EVENT:
          close();
          break;
        default:
          break;
      }
    }
  }

 private:
  struct Frame {
    Node node;
    anchor_t anchor = kNoAnchor;
    bool have_key = false;  // a mapping's key has been read, its value is next
    std::string key, key_where;
    std::unordered_map<std::string, std::size_t> index;  // key -> entry, past kIndexFrom keys
  };
  // Duplicate keys: a linear scan for small mappings, an index for large ones (a
  // 180,000-entry `variants:` would otherwise compare every key with every other).
  static constexpr std::size_t kIndexFrom = 16;

  static std::string_view text_of(const yaml_char_t* s) {
    return s ? std::string_view(reinterpret_cast<const char*>(s)) : std::string_view();
  }

  // A new anchor `name` (none: kNoAnchor); an alias to it from here on finds this definition.
  anchor_t define(std::string_view name, const Mark&) {
    if (name.empty()) return kNoAnchor;
    anchors_.emplace_back();
    by_name_[std::string(name)] = anchors_.size() - 1;
    return anchors_.size() - 1;
  }

  void on_null(const Mark& mark, anchor_t anchor) {
    if (error_) return;
    if (key_expected()) return key_error(mark, "list");  // a null key: not a plain name
    Node n = start(mark);
    if (error_) return;
    n.kind = Node::Kind::Null;
    finish(std::move(n), anchor);
  }
  void on_alias(const Mark& mark, std::string_view name) {
    auto it = by_name_.find(std::string(name));
    if (it == by_name_.end())
      throw YamlSyntaxError{"the alias *" + std::string(name) + " names no anchor defined before it", mark};
    if (error_) return;
    const anchor_t anchor = it->second;
    if (!anchors_[anchor]) {
      // Defined but not complete: the alias is inside the value its anchor names.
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
  void on_scalar(const Mark& mark, bool quoted, std::string_view anchor_name, std::string value) {
    const anchor_t anchor = define(anchor_name, mark);
    if (error_) return;
    if (key_expected()) {
      std::string kw = mark_where(file_, mark);
      if (kw.empty()) kw = frames_.back().node.where;
      if (anchor != kNoAnchor) {  // an anchored key: a scalar Node for later aliases
        Node k;
        k.kind = Node::Kind::Scalar;
        k.text = value;
        k.quoted = quoted;
        k.where = k.key_where = kw;
        store_anchor(anchor, k);
      }
      return set_key(value, kw);
    }
    Node n = start(mark);
    if (error_) return;
    n.kind = Node::Kind::Scalar;
    n.text = std::move(value);
    n.quoted = quoted;
    finish(std::move(n), anchor);
  }

  bool key_expected() const {
    return !frames_.empty() && frames_.back().node.is_map() && !frames_.back().have_key;
  }
  std::string fallback_here() const {
    if (frames_.empty()) return fallback_;
    const Frame& f = frames_.back();
    return f.node.is_map() ? f.key_where : f.node.where;
  }
  std::string where_of(const Mark& mark, const std::string& fallback) const {
    std::string w = mark_where(file_, mark);
    return w.empty() ? fallback : w;
  }
  void set_error(const std::string& where, const std::string& msg) {
    if (!error_) error_ = where + ": " + msg;
  }
  void key_error(const Mark& mark, const char* what) {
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
  Node start(const Mark& mark) {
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
  void open(const Mark& mark, std::string_view anchor_name, Node::Kind kind) {
    const anchor_t anchor = define(anchor_name, mark);
    if (error_) return;
    if (key_expected()) return key_error(mark, kind == Node::Kind::Map ? "mapping" : "list");
    if (frames_.size() >= kMaxDepth)
      return set_error(where_of(mark, fallback_here()),
                       "YAML nested more than " + std::to_string(kMaxDepth) + " levels deep");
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
  void store_anchor(anchor_t anchor, const Node& n) { anchors_[anchor] = n; }
  void finish(Node n, anchor_t anchor) {
    if (anchor != kNoAnchor) store_anchor(anchor, n);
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
    if (n.is_null()) n.where = f.key_where;  // a null value is placed at its key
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
  std::vector<std::optional<Node>> anchors_;  // by anchor number; empty until complete
  std::unordered_map<std::string, anchor_t> by_name_;
  Node root_;
  std::optional<std::string> error_;
};

// YAML text -> Node; throws YamlSyntaxError for a syntax error, BadInput for the rest.
Node parse_text(const std::string& text, const std::string& file, const std::string& fallback) {
  NodeBuilder builder(file, fallback);
  builder.parse(text);
  return builder.take();
}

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
  auto text = read_file(p);
  if (!text) fail(where, "cannot read " + what + " '" + p.string() + "'");
  return std::move(*text);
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
    } catch (const YamlSyntaxError& e) {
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

// A flat mapping of scalars as raw parameters (component bodies, eval, budget); a sequence of
// scalars is one value, "[a, b]" (a list parameter's text: MlpTorso's widths).
RawParams raw_params(const Node& comp, const std::string& owner, std::string_view skip) {
  RawParams raw;
  for (const auto& [k, v] : comp.map) {
    if (k == skip) continue;
    if (v.kind == Node::Kind::Seq) {
      std::string text = "[";
      for (std::size_t i = 0; i < v.seq.size(); ++i) {
        if (!v.seq[i].is_scalar())
          fail(v.seq[i].where, owner + "." + k + ": a list's elements are single values, got " +
                                   v.seq[i].describe());
        text += (i ? ", " : "") + v.seq[i].text;
      }
      raw[k] = RawValue{text + "]", v.key_where};
      continue;
    }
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
  std::map<std::string, std::string> settings;  // {type key: type, param: canonical text, ...}
  std::string hash_text;  // the settings as nlohmann's dump() of them, without budget.wall_s
  // The settings as JSON, built the first time a cell keeps its configuration.
  mutable std::optional<nlohmann::json> canonical;
  const nlohmann::json& canonical_json() const {
    if (!canonical) {
      nlohmann::json j = nlohmann::json::object();
      for (const auto& [k, v] : settings) j[k] = v;
      canonical = std::move(j);
    }
    return *canonical;
  }
};

struct RoleMemo {
  // role -> config_key -> its check; a role's table is emptied past kMaxPerRole entries (a
  // design where every cell has its own temperature would otherwise keep them all).
  // A role that found nothing in its first kGiveUpAfter lookups is no longer memoised (every
  // cell has its own: the lookups and the kept checks only cost; a cell's check then dies with
  // it, and the allocator reuses its memory at once).
  static constexpr std::size_t kMaxPerRole = 1024;
  static constexpr std::size_t kGiveUpAfter = 4096;
  struct Table {
    std::unordered_map<std::string, std::shared_ptr<const RoleCheck>> checks;
    std::size_t lookups = 0, hits = 0;
    bool off() const { return lookups >= kGiveUpAfter && hits == 0; }
  };
  std::map<std::string, Table, std::less<>> checks;
  // A role no override of the cell touches is the base's own node, the same in every cell: its
  // check is found by the node's address (no key to build).
  std::unordered_map<const Node*, std::shared_ptr<const RoleCheck>> stable;
  std::vector<std::string> roles;  // the known roles (the registry's, env, budget), once
  std::string key;  // scratch
};

struct Validated {
  TrialConfig config;
  nlohmann::json canonical;
  std::vector<RoleSettings> settings;  // by role name; into `checks` and the view's keys
  std::vector<std::shared_ptr<const RoleCheck>> checks;  // the roles' checks made for this cell
};

// A cell's configuration as validate_cell reads it: its roles in order, each the base's own node
// (stable: no override of the cell touches the role) or the cell's copy of it.
struct RoleEntry {
  const std::string* role;
  const Node* comp;
  bool stable = false;
};
using RoleView = std::vector<RoleEntry>;

// The agent's role defaults (ComponentInfo::role_defaults, as apply_role_defaults applies them
// to a TrialConfig) applied to a cell's view: a role it leaves out becomes the default
// component, a component of the default's type gets the parameters it leaves unset. The nodes
// made are kept in `made` (stable addresses); their places say whose default they are.
void apply_role_defaults(RoleView& view, const ComponentRegistry& reg,
                         std::deque<std::pair<std::string, Node>>& made) {
  const auto agent = std::find_if(view.begin(), view.end(),
                                  [](const RoleEntry& e) { return *e.role == "agent"; });
  if (agent == view.end() || !agent->comp->is_map()) return;
  const Node* type = agent->comp->find("type");
  if (!type || !type->is_scalar() || !reg.has("agent", type->text)) return;
  const ComponentInfo& info = reg.info("agent", type->text);
  auto scalar = [](const std::string& text, const std::string& where) {
    Node n;
    n.kind = Node::Kind::Scalar;
    n.text = text;
    n.where = n.key_where = where;
    return n;
  };
  auto find = [&](const std::string& role) {
    return std::find_if(view.begin(), view.end(), [&](const RoleEntry& e) { return *e.role == role; });
  };
  const auto edits = role_default_edits(
      info,
      [&](const std::string& role) -> std::optional<std::string> {
        const auto it = find(role);
        if (it == view.end()) return std::nullopt;
        const Node* t = it->comp->is_map() ? it->comp->find("type") : nullptr;
        return t && t->is_scalar() ? t->text : std::string();
      },
      [&](const std::string& role, const std::string& key) {
        return find(role)->comp->find(key) != nullptr;
      });
  for (const auto& e : edits) {
    Node comp;
    if (e.add_role) {
      comp.kind = Node::Kind::Map;
      comp.where = comp.key_where = e.where;
      comp.map.emplace_back("type", scalar(e.type, e.where));
    } else {
      comp = *find(e.role)->comp;
    }
    for (const auto& [k, v] : e.params) comp.map.emplace_back(k, scalar(v, e.where));
    made.emplace_back(e.role, std::move(comp));
    const RoleEntry entry{&made.back().first, &made.back().second, false};
    if (e.add_role)
      view.push_back(entry);
    else
      *find(e.role) = entry;
  }
}

RoleView view_of(const Node& cfg) {
  RoleView v;
  v.reserve(cfg.map.size());
  for (const auto& [role, comp] : cfg.map) v.push_back({&role, &comp, false});
  return v;
}

// partial: the manifest's base, which cells complete: every role present is checked (known role,
// known type, every parameter's name, type and range), but not that the configuration is whole
// nor how its parts compose (a cell may add or replace a role).
// memo: the checked roles of earlier cells (updated); hash_text: set to the text whose hash is the
// cell's id (the canonical JSON without budget.wall_s, as nlohmann's dump() prints it).
// want_config: fill the result's config and canonical JSON (else only the checks and hash_text).
Validated validate_cell(const RoleView& base, const std::string& where, const ComponentRegistry& reg,
                        const envs::EnvRegistry& envs, bool partial = false,
                        RoleMemo* memo = nullptr, std::string* hash_text = nullptr,
                        bool want_config = true) {
  Validated out;
  std::vector<std::string> own_roles;
  if (!memo || memo->roles.empty()) {
    own_roles = reg.roles();
    own_roles.push_back("env");
    own_roles.push_back("budget");
    if (memo) memo->roles = std::move(own_roles);
  }
  const std::vector<std::string>& roles = memo ? memo->roles : own_roles;
  struct Checked {
    std::string_view role;
    std::string owner;
    const RoleCheck* check;  // owned by the memo, or by `fresh`
    const ComponentInfo* info = nullptr;
    const ParamSet& params() const { return check->params; }
  };
  std::vector<std::shared_ptr<const RoleCheck>>& fresh = out.checks;
  std::vector<Checked> checked;
  checked.reserve(base.size());
  if (hash_text) *hash_text = "{";
  for (const RoleEntry& entry : base) {
    const std::string& role = *entry.role;
    const Node& comp = *entry.comp;
    if (memo && entry.stable) {
      if (auto it = memo->stable.find(&comp); it != memo->stable.end()) {
        const RoleCheck* check = it->second.get();
        if (want_config) {
          out.canonical[role] = check->canonical_json();
          out.config[role] = check->config;
        }
        checked.push_back({role, role == "budget" ? "budget" : role + " " + check->config.type,
                           check, check->info});
        continue;
      }
    }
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
    RoleMemo::Table* table = nullptr;
    if (memo) {
      table = &memo->checks[role];
      if (table->off()) {
        table = nullptr;
      } else {
        config_key(cc, memo->key);
        ++table->lookups;
        if (auto it = table->checks.find(memo->key); it != table->checks.end()) {
          check = it->second;
          ++table->hits;
        }
      }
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
      rc->settings = rc->params.canonical();
      if (role != "budget") rc->settings.emplace(tk, cc.type);  // a parameter of that name wins
      append_json_object(rc->hash_text, rc->settings, role == "budget" ? "wall_s" : "");
      rc->config = std::move(cc);
      check = std::move(rc);
      if (table) {
        if (table->checks.size() >= RoleMemo::kMaxPerRole) table->checks.clear();
        table->checks.emplace(memo->key, check);
        if (table->off()) table->checks.clear();
      }
    }
    if (memo && entry.stable) memo->stable.emplace(&comp, check);
    if (want_config) {
      out.canonical[role] = check->canonical_json();
      out.config[role] = check->config;
    }
    checked.push_back({role, owner, check.get(), check->info});
    fresh.push_back(std::move(check));
  }
  // The roles by name (a name appears once: the view comes from a mapping).
  std::vector<const Checked*> sorted;
  sorted.reserve(checked.size());
  for (const auto& c : checked) sorted.push_back(&c);
  std::sort(sorted.begin(), sorted.end(),
            [](const Checked* a, const Checked* b) { return a->role < b->role; });
  auto where_of = [&](std::string_view role) -> const std::string& {
    for (const auto& c : checked)
      if (c.role == role) return c.check->config.where;
    return where;
  };
  out.settings.reserve(sorted.size());
  for (const Checked* c : sorted) out.settings.push_back({c->role, &c->check->settings});
  if (hash_text) {
    // nlohmann's dump() of {role: component, ...}: keys in sorted order, no spaces.
    bool first = true;
    for (const Checked* c : sorted) {
      *hash_text += first ? "" : ",";
      append_json_string(*hash_text, std::string(c->role));
      *hash_text += ':';
      *hash_text += c->check->hash_text;
      first = false;
    }
    *hash_text += "}";
  }
  if (partial) return out;
  for (const char* r : {"env", "agent", "budget"})
    if (std::none_of(checked.begin(), checked.end(), [&](const Checked& c) { return c.role == r; }))
      fail(where, std::string("the configuration has no ") + r);

  // Composition: every need of a component is provided by another.
  std::vector<ComposedPart> parts;
  for (const auto& c : checked) parts.push_back({c.owner, c.info, &c.params()});
  if (const auto unmet = unmet_need(parts)) fail(where_of(checked[unmet->part].role), unmet->message);
  // Roles: each one the agent uses, each one it needs present, each of a type it can take.
  for (const auto& c : checked) {
    if (c.role != "agent" || !c.info) continue;
    std::vector<RoleChoice> present;
    for (const Checked* x : sorted) present.push_back({std::string(x->role), x->check->config.type});
    if (const auto bad = role_misuse(*c.info, c.params(), present))
      fail(bad->where.empty() ? where_of(bad->role) : bad->where, bad->message);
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
        fail(w.empty() ? where_of(c.role) : w,
             c.owner + ": " + k + " (" + short_number(*lo_v) + ") must not exceed " + hi + " (" +
                 short_number(*hi_v) + ")");
      }
    }
  }
  // Potential-based shaping keeps the optimal policy only with the discount the returns use
  // (Ng, Harada & Russell 1999: F = gamma * phi(s') - phi(s)): the one a component of this
  // configuration declares (ComponentInfo::discount: dqn's gamma, ppo's advantage's, grpo 1).
  const Checked* discounter = nullptr;
  for (const auto& c : checked)
    if (c.info && c.info->discount) discounter = &c;
  for (const auto& c : checked) {
    const auto& can = c.params().canonical();
    auto sg = can.find("shaping_gamma");
    if (sg == can.end() || !discounter) continue;
    auto on = can.find("reward_shaping");
    if (on != can.end() && on->second != "true") continue;
    const ComponentInfo::Discount& d = *discounter->info->discount;
    std::optional<double> gv = d.fixed;
    std::string what = discounter->owner + "'s discount (" + short_number(d.fixed) +
                       ": its returns are undiscounted)";
    if (!d.key.empty()) {
      gv = parse_double(discounter->params().canonical().at(d.key));
      const std::string gw = discounter->params().where(d.key);
      what = discounter->owner + "." + d.key + " (" + short_number(gv.value_or(0)) + ", " +
             (gw.empty() ? where_of(discounter->role) : gw) + ")";
    }
    auto sgv = parse_double(sg->second);
    if (sgv && gv && *sgv != *gv) {
      std::string w = c.params().was_given("shaping_gamma") ? c.params().where("shaping_gamma")
                                                          : where_of(c.role);
      fail(w, c.owner + ".shaping_gamma (" + short_number(*sgv) + ") must equal " + what +
                  ", the discount of this trial's returns, when reward shaping is on "
                  "(potential-based shaping keeps the optimal policy only with that discount)");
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
  } catch (const YamlSyntaxError& e) {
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
const Node* value_at(const Node& cfg, const std::vector<std::string>& path,
                     const RoleLookup* untouched) {
  const Node* n = untouched ? (*untouched)(path[0], cfg) : cfg.find(path[0]);
  if (!n) return nullptr;
  if (path.size() == 2 && n->is_scalar() && path[1] == type_key(path[0])) return n;
  for (std::size_t i = 1; i < path.size() && n; ++i) n = n->is_map() ? n->find(path[i]) : nullptr;
  return n;
}
}  // namespace

void apply_conditional(Node& cfg, const Node& items, const RoleLookup* roles) {
  bool matched = false;
  std::string seen;
  for (const auto& item : items.seq) {
    bool ok = true;
    if (const Node* when = item.find("when"))
      for (const auto& [key, want] : when->map) {
        const Node* have = value_at(cfg, split_path(key, want.key_where), roles);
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
    } catch (const YamlSyntaxError& e) {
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
  validate_cell(view_of(out.base), base->key_where, components, envs, /*partial=*/true);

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
  std::deque<std::pair<std::string, Node>> made;  // a cell's role defaults (apply_role_defaults)
  // A cell copies only the roles its overrides name (an override's key starts with its role);
  // the others it reads from the base in place.
  std::unordered_set<std::string_view> touched;
  auto touch = [&](const Node& ov) {
    if (!ov.is_map()) return;  // apply_override reports it
    for (const auto& [key, v] : ov.map) touched.insert(std::string_view(key).substr(0, key.find('.')));
  };
  const RoleLookup lookup = [&](const std::string& role, const Node& cfg) -> const Node* {
    return touched.count(role) ? cfg.find(role) : base->find(role);
  };
  const bool want_config = options.keep_configs;
  for (auto& dc : cells) {
    touched.clear();
    for (const auto& ov : dc.overrides) {
      if (ov->kind != Node::Kind::Seq) {
        touch(*ov);
        continue;
      }
      for (const auto& item : ov->seq)
        if (const Node* set = item.find("set")) touch(*set);
    }
    for (const auto& ov : set_overrides) touch(ov);
    Node cfg;
    cfg.kind = Node::Kind::Map;
    cfg.where = base->where;
    cfg.key_where = base->key_where;
    for (const auto& [role, comp] : base->map)
      if (touched.count(role)) cfg.map.emplace_back(role, comp);
    for (const auto& ov : dc.overrides)
      if (ov->kind != Node::Kind::Seq) apply_override(cfg, *ov);
    for (const auto& ov : dc.overrides)
      if (ov->kind == Node::Kind::Seq) apply_conditional(cfg, *ov, &lookup);
    for (const auto& ov : set_overrides) apply_override(cfg, ov);
    // The roles in the base's order (each the cell's copy where it has one), then those the
    // cell added, in the order it added them.
    RoleView view;
    view.reserve(base->map.size() + cfg.map.size());
    for (const auto& entry : base->map) {
      const std::string& role = entry.first;
      if (!touched.count(role)) view.push_back({&role, &entry.second, true});
      else if (const auto it = std::find_if(cfg.map.begin(), cfg.map.end(),
                                            [&](const auto& e) { return e.first == role; });
               it != cfg.map.end())
        view.push_back({&it->first, &it->second, false});
    }
    for (const auto& [role, comp] : cfg.map)
      if (!base->find(role)) view.push_back({&role, &comp, false});
    made.clear();
    apply_role_defaults(view, components, made);
    Validated v = validate_cell(view, base->key_where, components, envs, false, &memo, &hash_text,
                                want_config);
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
    if (options.on_cell) options.on_cell(c, v.settings);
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

  spec.manifest_hash = manifest_hash(spec);
  return out;
}

StudySpec load_study(const std::string& path, const std::vector<std::string>& sets,
                     std::optional<int> seeds_override, const ComponentRegistry& components,
                     const envs::EnvRegistry& envs) {
  return load_study_detailed(path, sets, seeds_override, components, envs).spec;
}

}  // namespace erts::study
