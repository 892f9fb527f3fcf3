// The YAML node tree: libyaml's parse events -> Node (NodeBuilder: places, anchors and aliases,
// duplicate keys, the value and depth limits), Node's accessors, and Node -> JSON.
#include "study/yaml_node.hpp"

#include <optional>
#include <unordered_map>

#include <yaml.h>

#include "core/error.hpp"
#include "core/params.hpp"
#include "study/manifest.hpp"

namespace erts::study {
namespace detail {
namespace {

Mark mark_of(const yaml_mark_t& m) { return {m.line, m.column, false}; }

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

}  // namespace

std::string mark_where(const std::string& file, const Mark& m) {
  if (m.null) return "";
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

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

}  // namespace detail

using namespace detail;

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
    throw BadInput((w.empty() ? file : w) + ": YAML syntax error: " + e.msg);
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

}  // namespace erts::study
