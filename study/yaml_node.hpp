// The YAML node tree the manifest is read into: Node (a value with the file:line:col it came
// from) and the libyaml-backed parser that builds it, with its limits on size and depth.
#pragma once
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace erts::study {

// A YAML value with the place it came from, kept through includes, merges and overrides.
struct Node {
  // Declared here, defaulted below the class: clang with libstdc++ cannot otherwise decide whether
  // std::pair<std::string, Node> is default-constructible while Node is still incomplete.
  Node() noexcept;
  Node(const Node&);
  Node(Node&&) noexcept;
  Node& operator=(const Node&);
  Node& operator=(Node&&) noexcept;
  ~Node();

  enum class Kind { Null, Scalar, Map, Seq };
  Kind kind = Kind::Null;
  std::string text;          // Scalar
  bool quoted = false;       // a quoted scalar is always a string (report JSON)
  std::vector<std::pair<std::string, Node>> map;  // Map, in file order
  std::vector<Node> seq;     // Seq
  std::string where;         // "file:line:col" of the value
  std::string key_where;     // of its key, for a mapping's value (else == where)

  bool is_map() const { return kind == Kind::Map; }
  bool is_scalar() const { return kind == Kind::Scalar; }
  bool is_null() const { return kind == Kind::Null; }
  const Node* find(std::string_view key) const;
  Node* find(std::string_view key);
  void set(const std::string& key, Node value);  // replace in place or append
  void erase(std::string_view key);
  std::string describe() const;  // "a mapping", "a list", "'text'", "nothing"
};
inline Node::Node() noexcept = default;
inline Node::Node(const Node&) = default;
inline Node::Node(Node&&) noexcept = default;
inline Node& Node::operator=(const Node&) = default;
inline Node& Node::operator=(Node&&) noexcept = default;
inline Node::~Node() = default;

// Parse YAML text; `file` names it in messages. Duplicate keys are errors.
Node parse_yaml(const std::string& text, const std::string& file);
// Report/metrics JSON: plain scalars become numbers or booleans where they read as one.
nlohmann::json to_json(const Node& n);

// The parser's parts the manifest's loader uses (its includes and --set values).
namespace detail {

// A place in the text (0-based, as libyaml counts); `null` where the parser gives none.
struct Mark {
  std::size_t line = 0, column = 0;
  bool null = true;
};

std::string mark_where(const std::string& file, const Mark& m);

// A YAML syntax error at `mark` (libyaml's problem and its context, or an alias to no anchor).
struct YamlSyntaxError {
  std::string msg;
  Mark mark;
};

// YAML text -> Node; throws YamlSyntaxError for a syntax error, BadInput for the rest.
Node parse_text(const std::string& text, const std::string& file, const std::string& fallback);

// Every value of `n` placed at `where` (a --set value is placed at its flag).
void set_origin(Node& n, const std::string& where);

}  // namespace detail
}  // namespace erts::study
