// Files and includes: reading a manifest, finding each `include:` (next to the including file,
// the nearest manifests/ folder, ./manifests), cycles, the top-level keys, and merging the
// included files under the including one.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "core/files.hpp"
#include "study/manifest.hpp"
#include "study/manifest_internal.hpp"

namespace erts::study::detail {
namespace fs = std::filesystem;

namespace {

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

}  // namespace

Node Loader::load(const fs::path& file, const std::string& display, const std::string& from) {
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

}  // namespace erts::study::detail
