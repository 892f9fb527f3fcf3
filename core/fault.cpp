#include "core/fault.hpp"

#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace erts {
namespace {

struct Plan {
  std::string name;  // empty: no fault planned
  long at = 0;       // the call of `name` that dies (1-based)
  long calls = 0;
};

Plan parse() {
  Plan p;
  const char* v = std::getenv("ERTS_FAULT");
  if (!v || !*v) return p;
  const char* colon = std::strrchr(v, ':');
  if (!colon) return p;
  char* end = nullptr;
  const long at = std::strtol(colon + 1, &end, 10);
  if (end == colon + 1 || *end != '\0' || at < 1) return p;
  p.name.assign(v, colon);
  p.at = at;
  return p;
}

}  // namespace

void fault_point(const char* name) {
  static Plan plan = parse();
  if (plan.name.empty() || plan.name != name) return;
  if (++plan.calls != plan.at) return;
  if (plan.name.ends_with("-sigint")) {
    ::kill(::getpid(), SIGINT);  // this process only; its handler (if any) runs, and it goes on
    return;
  }
  ::kill(0, SIGKILL);  // the whole process group, this process included
  ::_exit(137);        // not reached
}

}  // namespace erts
