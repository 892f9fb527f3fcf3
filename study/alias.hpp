// The algebra of regular two-level fractional factorials (Box, Hunter & Hunter 2005, ch. 6;
// Montgomery, Design and Analysis of Experiments, ch. 8). Pure: no I/O, no registry.
//
// Factors are numbered 0..k-1 and written A, B, C, ... in that order (letters beyond Z are
// not needed: a word is a 32-bit mask, so k <= 26). An effect is a word: the set of factors
// it involves (A = main effect, AB = two-way interaction, ...); multiplying two words is the
// symmetric difference of their sets (A * A = I), i.e. XOR of the masks.
//
// A 2^(k-p) design runs the full factorial of the k - p basic factors and sets each of the p
// generated factors G to the product (in +-1 coding) of a word W of basic factors: G = W.
// Each generator gives the defining word G W (G * W = I); the defining relation is the group
// the generators span: every non-empty product of generators, 2^p - 1 words. The resolution
// is the length of its shortest word. The aliases of an effect E are E * w for every word w
// of the defining relation: E and they have the same +-1 column over the runs.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace erts::study {

using Word = std::uint32_t;

int word_length(Word w);
// "ABD" (letters in factor order); "I" for the empty word.
std::string word_text(Word w);
// Parses letters ("ABCDE", order free, no repeats); throws std::invalid_argument.
Word parse_word(const std::string& letters, int k);

struct Fraction {
  int k = 0;                       // factors
  std::vector<Word> generators;    // defining words G*W, one per generated factor
  std::vector<Word> relation;      // all 2^p - 1 non-empty products, sorted by (length, text)
  int resolution = 0;              // 0 for a full factorial (no defining word)
  int runs() const { return 1 << (k - static_cast<int>(generators.size())); }
};

// Throws std::invalid_argument when the generators are dependent (a product of some of them
// is I) or a word is empty.
Fraction make_fraction(int k, const std::vector<Word>& defining_words);

// E and its aliases, E first, then by (length, text); words longer than max_len are dropped
// (max_len 0: keep all).
std::vector<Word> alias_chain(const Fraction& f, Word e, int max_len = 0);

// Roman numeral of the resolution ("III", "IV", "V", ...).
std::string roman(int n);

}  // namespace erts::study
