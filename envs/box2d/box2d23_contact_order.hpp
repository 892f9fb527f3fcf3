// Box2D 2.3's contact order, restored in a Box2D 2.4 world.
//
// Why: the order in which contacts sit in the world's contact list and in each body's contact-
// edge list is the order the island solver visits them (Gauss-Seidel: the order changes the
// result), and the order of the listener's Begin/EndContact calls. Box2D 2.3's broad phase sorts
// each batch of new pairs by (lower proxy id, higher proxy id) before creating the contacts, each
// prepended to the lists; 2.4's (b2BroadPhase::UpdatePairs) creates them in tree-query order. For
// BipedalWalker that alone moves the first step with torque by up to 0.3 rad in a knee.
//
// How: a b2ContactFilter (Box2D's default category/mask/group rule) that records, for every
// contact it admits, the batch it is created in (next_batch() separates Box2D's
// FindNewContacts calls: call it from every listener callback and before each b2World::Step)
// and its proxy ids. sort_lists() then relinks the lists into 2.3's order: newest batch first,
// within a batch descending (lower id, higher id). Box2D offers no API for that: the links are
// b2Contact's protected m_prev/m_next and b2Body's private m_contactList, reached through
// the standard's explicit-instantiation access rule (box2d23_contact_order.cpp).
//
// Safety: relinking while Box2D iterates a list would corrupt the iteration. sort_lists() writes
// nothing when the lists already are in order, so it may be called from PreSolve during
// b2World::SolveTOI (whose island building iterates body lists after the first PreSolve of a
// TOI event); the world list is relinked only when `world_list` is true, which is safe outside
// b2World::Step (and inside it only where Box2D does not iterate the world's contact list: not
// from a listener called by b2ContactManager::Collide).
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <box2d/b2_world_callbacks.h>

class b2World;
class b2Body;
class b2Fixture;
class b2Contact;
struct b2ContactEdge;

namespace erts::envs::box2d {

class ContactOrder23 final : public b2ContactFilter {
 public:
  bool ShouldCollide(b2Fixture* fixture_a, b2Fixture* fixture_b) override;
  void next_batch() { ++batch_; }
  // Relinks the contact-edge lists of `bodies` (and, if world_list, the world's contact list)
  // into Box2D 2.3's order; writes nothing if they already are.
  void sort_lists(b2World& world, std::span<b2Body* const> bodies, bool world_list);
  void clear();

 private:
  struct Key {
    std::uint64_t batch;
    std::int32_t low, high;  // proxy ids
  };
  using Pair = std::pair<const b2Fixture*, const b2Fixture*>;
  static Pair pair_of(const b2Fixture* a, const b2Fixture* b);
  Key key_of(const b2Fixture* a, const b2Fixture* b) const;
  // The latest contact of each fixture pair: an open-addressing hash table (linear probing,
  // power-of-two size, at most half full; entries are only added or overwritten).
  struct Slot {
    Pair pair{nullptr, nullptr};  // first == nullptr: empty
    Key key{};
  };
  std::size_t slot_of(const Pair& p) const;  // its slot, or the empty one where it would go
  void grow();
  void sort_body_lists(std::span<b2Body* const> bodies);
  void sort_world_list(b2World& world);
  std::vector<Slot> slots_;
  std::size_t used_ = 0;
  std::uint64_t batch_ = 0;
  // Contacts admitted so far, and its value when sort_lists last left the lists of these bodies
  // (and of this world) in order: removing contacts keeps a list in order, only new ones
  // (prepended) can break it, so until the next one sort_lists need not look again.
  std::uint64_t admitted_ = 0;
  bool bodies_in_order_ = false, world_in_order_ = false;
  std::uint64_t bodies_checked_at_ = 0, world_checked_at_ = 0;
  std::vector<b2Body*> checked_bodies_;
  const b2World* checked_world_ = nullptr;
  // sort_lists's scratch lists, kept to avoid allocating on every call.
  std::vector<std::pair<Key, b2ContactEdge*>> edges_;
  std::vector<std::pair<Key, b2Contact*>> contacts_;
};

}  // namespace erts::envs::box2d
