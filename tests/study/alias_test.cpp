// The two-level fraction algebra (study/alias.hpp) against the textbook tables: defining
// relations, resolutions and alias chains of a half and a quarter fraction.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "study/alias.hpp"

namespace erts::study {
namespace {

std::set<std::string> chain_set(const Fraction& f, const std::string& e) {
  std::set<std::string> s;
  for (Word w : alias_chain(f, parse_word(e, f.k))) s.insert(word_text(w));
  return s;
}

std::set<std::string> words(std::initializer_list<const char*> ws) { return {ws.begin(), ws.end()}; }

TEST(Alias, HalfFractionResolutionSix) {
  // 2^(6-1), I = ABCDEF: mains alias five-factor, two-way four-factor interactions; three-way
  // interactions are aliased in pairs (ABC = DEF).
  const Fraction f = make_fraction(6, {parse_word("ABCDEF", 6)});
  EXPECT_EQ(f.resolution, 6);
  EXPECT_EQ(roman(f.resolution), "VI");
  EXPECT_EQ(f.runs(), 32);
  ASSERT_EQ(f.relation.size(), 1u);
  EXPECT_EQ(word_text(f.relation[0]), "ABCDEF");
  EXPECT_EQ(chain_set(f, "A"), words({"A", "BCDEF"}));
  EXPECT_EQ(chain_set(f, "F"), words({"F", "ABCDE"}));
  EXPECT_EQ(chain_set(f, "AB"), words({"AB", "CDEF"}));
  EXPECT_EQ(chain_set(f, "EF"), words({"EF", "ABCD"}));
  EXPECT_EQ(chain_set(f, "ABC"), words({"ABC", "DEF"}));
  EXPECT_EQ(chain_set(f, "ACE"), words({"ACE", "BDF"}));
  // No two effects of order <= 2 share a chain; the 20 three-way interactions form 10 pairs.
  std::set<std::set<std::string>> three;
  for (Word w = 1; w < 64; ++w)
    if (word_length(w) == 3) three.insert(chain_set(f, word_text(w)));
  EXPECT_EQ(three.size(), 10u);
}

TEST(Alias, QuarterFractionResolutionFourIsTheTextbookTable) {
  // 2^(6-2), E = ABC, F = BCD: I = ABCE = BCDF = ADEF (Montgomery, Design and Analysis of
  // Experiments, Table 8.9; Box, Hunter & Hunter, Table 6.x).
  const Fraction f = make_fraction(6, {parse_word("ABCE", 6), parse_word("BCDF", 6)});
  EXPECT_EQ(f.resolution, 4);
  EXPECT_EQ(roman(f.resolution), "IV");
  EXPECT_EQ(f.runs(), 16);
  std::set<std::string> rel;
  for (Word w : f.relation) rel.insert(word_text(w));
  EXPECT_EQ(rel, words({"ABCE", "BCDF", "ADEF"}));
  const std::map<std::string, std::set<std::string>> table = {
      {"A", words({"A", "BCE", "DEF", "ABCDF"})},  {"B", words({"B", "ACE", "CDF", "ABDEF"})},
      {"C", words({"C", "ABE", "BDF", "ACDEF"})},  {"D", words({"D", "BCF", "AEF", "ABCDE"})},
      {"E", words({"E", "ABC", "ADF", "BCDEF"})},  {"F", words({"F", "BCD", "ADE", "ABCEF"})},
      {"AB", words({"AB", "CE", "ACDF", "BDEF"})}, {"AC", words({"AC", "BE", "ABDF", "CDEF"})},
      {"AD", words({"AD", "EF", "BCDE", "ABCF"})}, {"AE", words({"AE", "BC", "DF", "ABCDEF"})},
      {"AF", words({"AF", "DE", "BCEF", "ABCD"})}, {"BD", words({"BD", "CF", "ACDE", "ABEF"})},
      {"BF", words({"BF", "CD", "ACEF", "ABDE"})}, {"ABD", words({"ABD", "CDE", "ACF", "BEF"})},
      {"ABF", words({"ABF", "CEF", "ACD", "BDE"})}};
  for (const auto& [e, chain] : table) {
    EXPECT_EQ(chain_set(f, e), chain) << e;
    for (const auto& a : chain) EXPECT_EQ(chain_set(f, a), chain) << a;  // a chain is a class
  }
  // 15 two-way interactions fall into the 7 classes above (AB..BF), none with a main effect.
  std::set<std::set<std::string>> two;
  for (Word w = 1; w < 64; ++w)
    if (word_length(w) == 2) two.insert(chain_set(f, word_text(w)));
  EXPECT_EQ(two.size(), 7u);
  EXPECT_THROW(make_fraction(6, {parse_word("ABCE", 6), parse_word("ABCE", 6)}), std::invalid_argument);
}

}  // namespace
}  // namespace erts::study
