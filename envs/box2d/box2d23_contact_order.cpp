#include "envs/box2d/box2d23_contact_order.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <functional>
#include <vector>

namespace erts::envs::box2d {

namespace {

// Box2D keeps the links this file relinks non-public. Protected members are reached through a
// pointer to member formed in a derived class; b2Body's private m_contactList through an
// explicit instantiation, where access checking does not apply ([temp.spec.general]/6).
struct ContactLinks : b2Contact {
  static constexpr b2Contact* b2Contact::*prev = &ContactLinks::m_prev;
  static constexpr b2Contact* b2Contact::*next = &ContactLinks::m_next;
};
struct FixtureLinks : b2Fixture {
  static constexpr b2FixtureProxy* b2Fixture::*proxies = &FixtureLinks::m_proxies;
};

struct BodyContactListTag {
  using type = b2ContactEdge* b2Body::*;
  friend type body_contact_list(BodyContactListTag);
};
template <BodyContactListTag::type Member>
struct BodyContactListAccess {
  friend BodyContactListTag::type body_contact_list(BodyContactListTag) { return Member; }
};
template struct BodyContactListAccess<&b2Body::m_contactList>;

std::int32_t proxy_id(const b2Fixture* f) { return (f->*FixtureLinks::proxies)[0].proxyId; }

}  // namespace

bool ContactOrder23::ShouldCollide(b2Fixture* fixture_a, b2Fixture* fixture_b) {
  if (!b2ContactFilter::ShouldCollide(fixture_a, fixture_b)) return false;
  // b2ContactManager::AddPair creates the contact right after this returns true.
  const std::int32_t a = proxy_id(fixture_a), b = proxy_id(fixture_b);
  if (2 * (used_ + 1) > slots_.size()) grow();
  const Pair p = pair_of(fixture_a, fixture_b);
  Slot& slot = slots_[slot_of(p)];
  if (slot.pair.first == nullptr) {
    slot.pair = p;
    ++used_;
  }
  slot.key = Key{batch_, std::min(a, b), std::max(a, b)};
  ++admitted_;
  return true;
}

void ContactOrder23::clear() {
  for (Slot& s : slots_) s = Slot{};
  used_ = 0;
  batch_ = 0;
  bodies_in_order_ = world_in_order_ = false;
}

std::size_t ContactOrder23::slot_of(const Pair& p) const {
  const auto a = reinterpret_cast<std::uintptr_t>(p.first);
  const auto b = reinterpret_cast<std::uintptr_t>(p.second);
  const std::size_t mask = slots_.size() - 1;
  std::size_t i = static_cast<std::size_t>((a * 0x9E3779B97F4A7C15ull) ^ (b * 0xC2B2AE3D27D4EB4Full)) >> 17;
  for (i &= mask; slots_[i].pair.first != nullptr && slots_[i].pair != p; i = (i + 1) & mask) {
  }
  return i;
}

void ContactOrder23::grow() {
  std::vector<Slot> old(slots_.empty() ? 64 : 2 * slots_.size());
  old.swap(slots_);
  for (const Slot& s : old)
    if (s.pair.first != nullptr) slots_[slot_of(s.pair)] = s;
}

ContactOrder23::Pair ContactOrder23::pair_of(const b2Fixture* a, const b2Fixture* b) {
  return std::less<const b2Fixture*>()(a, b) ? Pair{a, b} : Pair{b, a};
}

ContactOrder23::Key ContactOrder23::key_of(const b2Fixture* a, const b2Fixture* b) const {
  if (!slots_.empty()) {
    const Slot& s = slots_[slot_of(pair_of(a, b))];
    if (s.pair.first != nullptr) return s.key;
  }
  const std::int32_t pa = proxy_id(a), pb = proxy_id(b);
  return Key{batch_ + 1, std::min(pa, pb), std::max(pa, pb)};  // not seen: treat as newest
}

namespace {
// Box2D 2.3's list order: newest batch first; within a batch, pairs in descending order (they
// were created in ascending order, each prepended).
template <class Key>
bool before(const Key& x, const Key& y) {
  if (x.batch != y.batch) return x.batch > y.batch;
  if (x.low != y.low) return x.low > y.low;
  return x.high > y.high;
}
}  // namespace

void ContactOrder23::sort_lists(b2World& world, std::span<b2Body* const> bodies, bool world_list) {
  const bool bodies_in_order = bodies_in_order_ && bodies_checked_at_ == admitted_ &&
                               std::equal(bodies.begin(), bodies.end(), checked_bodies_.begin(),
                                          checked_bodies_.end());
  if (!bodies_in_order) sort_body_lists(bodies);
  if (!world_list) return;
  if (world_in_order_ && world_checked_at_ == admitted_ && checked_world_ == &world) return;
  sort_world_list(world);
}

void ContactOrder23::sort_body_lists(std::span<b2Body* const> bodies) {
  auto& edges = edges_;
  for (b2Body* body : bodies) {
    edges.clear();
    for (b2ContactEdge* e = body->GetContactList(); e; e = e->next)
      edges.emplace_back(key_of(e->contact->GetFixtureA(), e->contact->GetFixtureB()), e);
    auto cmp = [](const auto& x, const auto& y) { return before(x.first, y.first); };
    if (std::is_sorted(edges.begin(), edges.end(), cmp)) continue;
    std::stable_sort(edges.begin(), edges.end(), cmp);
    for (std::size_t i = 0; i < edges.size(); ++i) {
      edges[i].second->prev = i > 0 ? edges[i - 1].second : nullptr;
      edges[i].second->next = i + 1 < edges.size() ? edges[i + 1].second : nullptr;
    }
    body->*body_contact_list(BodyContactListTag{}) = edges.front().second;
  }
  bodies_in_order_ = true;
  bodies_checked_at_ = admitted_;
  checked_bodies_.assign(bodies.begin(), bodies.end());
}

void ContactOrder23::sort_world_list(b2World& world) {
  world_in_order_ = true;
  world_checked_at_ = admitted_;
  checked_world_ = &world;
  auto& manager = const_cast<b2ContactManager&>(world.GetContactManager());
  auto& contacts = contacts_;
  contacts.clear();
  for (b2Contact* c = manager.m_contactList; c; c = c->GetNext())
    contacts.emplace_back(key_of(c->GetFixtureA(), c->GetFixtureB()), c);
  auto cmp = [](const auto& x, const auto& y) { return before(x.first, y.first); };
  if (std::is_sorted(contacts.begin(), contacts.end(), cmp)) return;
  std::stable_sort(contacts.begin(), contacts.end(), cmp);
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    contacts[i].second->*ContactLinks::prev = i > 0 ? contacts[i - 1].second : nullptr;
    contacts[i].second->*ContactLinks::next =
        i + 1 < contacts.size() ? contacts[i + 1].second : nullptr;
  }
  manager.m_contactList = contacts.front().second;
}

}  // namespace erts::envs::box2d
