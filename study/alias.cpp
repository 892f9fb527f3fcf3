// The two-level fraction algebra: words, defining relations, resolutions, alias chains
// (study/alias.hpp).
#include "study/alias.hpp"

#include <algorithm>
#include <bit>
#include <stdexcept>

namespace erts::study {

int word_length(Word w) { return std::popcount(w); }

std::string word_text(Word w) {
  if (w == 0) return "I";
  std::string s;
  for (int i = 0; i < 32; ++i)
    if (w & (Word{1} << i)) s += static_cast<char>('A' + i);
  return s;
}

Word parse_word(const std::string& letters, int k) {
  Word w = 0;
  for (char c : letters) {
    if (c == ' ' || c == '*') continue;
    const int i = c - 'A';
    if (i < 0 || i >= k)
      throw std::invalid_argument("'" + std::string(1, c) + "' is not a factor letter (A.." +
                                  std::string(1, static_cast<char>('A' + k - 1)) + ")");
    const Word bit = Word{1} << i;
    if (w & bit) throw std::invalid_argument("letter " + std::string(1, c) + " repeats in '" + letters + "'");
    w |= bit;
  }
  if (w == 0) throw std::invalid_argument("empty word '" + letters + "'");
  return w;
}

namespace {
bool word_less(Word a, Word b) {
  const int la = word_length(a), lb = word_length(b);
  if (la != lb) return la < lb;
  return word_text(a) < word_text(b);
}
}  // namespace

Fraction make_fraction(int k, const std::vector<Word>& defining_words) {
  if (k < 1 || k > 26) throw std::invalid_argument("a two-level design has 1..26 factors");
  Fraction f;
  f.k = k;
  f.generators = defining_words;
  const std::size_t p = defining_words.size();
  if (static_cast<int>(p) >= k) throw std::invalid_argument("more generators than factors allow");
  for (std::size_t mask = 1; mask < (std::size_t{1} << p); ++mask) {
    Word w = 0;
    for (std::size_t j = 0; j < p; ++j)
      if (mask & (std::size_t{1} << j)) w ^= defining_words[j];
    if (w == 0) throw std::invalid_argument("the generators are dependent: a product of some of them is I");
    f.relation.push_back(w);
  }
  std::sort(f.relation.begin(), f.relation.end(), word_less);
  f.resolution = f.relation.empty() ? 0 : word_length(f.relation.front());
  return f;
}

std::vector<Word> alias_chain(const Fraction& f, Word e, int max_len) {
  std::vector<Word> out;
  for (Word w : f.relation) {
    const Word a = e ^ w;
    if (max_len == 0 || word_length(a) <= max_len) out.push_back(a);
  }
  std::sort(out.begin(), out.end(), word_less);
  out.insert(out.begin(), e);
  return out;
}

std::string roman(int n) {
  static const char* r[] = {"0", "I", "II", "III", "IV", "V", "VI", "VII", "VIII", "IX", "X",
                            "XI", "XII", "XIII", "XIV", "XV", "XVI"};
  return n >= 0 && n <= 16 ? r[n] : std::to_string(n);
}

}  // namespace erts::study
