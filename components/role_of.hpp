// The role an interface is built for, bound once, in the interface's own header:
//
//   class Temperature { ... };
//   template <> struct RoleOf<Temperature> { static constexpr std::string_view name = "temperature"; };
//
// ComponentRegistry::add<T> refuses to register a T under another role, and ComponentRegistry::make<T>
// and Roles::make<T> (components/roles.hpp) find the role here, so that no caller writes a role's
// name beside the type it builds it as.
#pragma once
#include <string_view>

namespace erts {

template <class T>
struct RoleOf;

// T has a role bound to it (a test's stand-in type may not).
template <class T>
concept HasRole = requires { RoleOf<T>::name; };

}  // namespace erts
