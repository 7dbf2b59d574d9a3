#pragma once
/// @file
/// The `Embedder` customization point (text to a fixed-size float vector) and the built-in
/// offline embedder: signed feature hashing of normalized manipulation vocabulary, no network and
/// no model file. docs/skills.md explains the pipeline and its limits.

#include <bimanual/error.hpp>

#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual {

namespace detail {

/// True when `E` has `dimension() const` returning something convertible to std::size_t.
template <class E>
concept has_embedding_dimension = requires(const E& e) {
  { e.dimension() } -> std::convertible_to<std::size_t>;
};

/// True when `E` has `embed(std::string_view) const` returning std::vector<float>.
template <class E>
concept has_text_embed = requires(const E& e, std::string_view text) {
  { e.embed(text) } -> std::same_as<std::vector<float>>;
};

/// True when `E` has `embed_batch(std::span<const std::string>) const` returning
/// std::vector<std::vector<float>>.
template <class E>
concept has_batch_embed = requires(const E& e, std::span<const std::string> texts) {
  { e.embed_batch(texts) } -> std::same_as<std::vector<std::vector<float>>>;
};

} // namespace detail

/// A text embedder: `dimension()` is the length of every vector `embed(text)` returns. Both are
/// called on a const object (keep caches or connections `mutable` or behind a pointer). Whether
/// `embed` throws is the embedder's choice; callers pass its exceptions on. Vectors need not be
/// normalized.
template <class E>
concept Embedder = detail::has_embedding_dimension<E> && detail::has_text_embed<E>;

/// An embedder that can also embed many texts in one call (one HTTP request, one model batch):
/// `embed_batch(texts)` returns one vector per text, in order.
template <class E>
concept BatchEmbedder = Embedder<E> && detail::has_batch_embed<E>;

/// Checks `E` against `Embedder` with a message naming the missing member; `true` when it passes.
template <class E>
constexpr bool check_embedder() noexcept {
  static_assert(detail::has_embedding_dimension<E>,
                "bimanual: an Embedder needs `std::size_t dimension() const` (the length of every embedding)");
  static_assert(detail::has_text_embed<E>,
                "bimanual: an Embedder needs `std::vector<float> embed(std::string_view) const`");
  return detail::has_embedding_dimension<E> && detail::has_text_embed<E>;
}

/// Embeds every text with `e`: one `embed_batch` call when `E` has one, else one `embed` per text.
/// Throws bimanual::error when the embedder returns the wrong number of vectors.
template <class E>
[[nodiscard]] std::vector<std::vector<float>> embed_all(const E& e, std::span<const std::string> texts) {
  static_assert(check_embedder<E>());
  std::vector<std::vector<float>> out;
  if constexpr (BatchEmbedder<E>) {
    out = e.embed_batch(texts);
    if (out.size() != texts.size())
      throw error("bimanual: embed_batch returned " + std::to_string(out.size()) + " vectors for " +
                  std::to_string(texts.size()) + " texts");
  } else {
    out.reserve(texts.size());
    for (const std::string& t : texts) out.push_back(e.embed(t));
  }
  return out;
}

/// Options of the built-in hashing embedder.
struct HashingEmbedderOptions {
  std::size_t dimension = 512;       ///< length of every vector (at least 1)
  float action_weight = 1.5f;        ///< weight of an action token (grasp, pour, open, handover, ...)
  float word_weight = 1.0f;          ///< weight of any other canonical word token
  float generic_word_weight = 0.5f;  ///< weight of low-information tokens (item, hand, prepositions, ...)
  float surface_word_weight = 0.4f;  ///< weight of a word's own lemma when the lexicon maps it elsewhere
  float bigram_weight = 0.4f;        ///< weight of each pair of consecutive canonical tokens
  float char_ngram_weight = 0.3f;    ///< total weight of one word's character n-grams
  std::size_t char_ngram_min = 3;    ///< shortest character n-gram (0 turns n-grams off)
  std::size_t char_ngram_max = 4;    ///< longest character n-gram
  std::uint64_t seed = 0;            ///< mixed into every hash; different seeds give unrelated spaces
};

namespace detail::hashing {

/// One lexicon entry: a lemma (or a space-separated phrase of lemmas) and the canonical tokens it
/// becomes (space-separated; empty means "drop it").
struct lexicon_entry {
  std::string_view from; ///< lemma or phrase
  std::string_view to;   ///< canonical tokens
};

/// Multi-word expressions, matched on lemmas before single words (longest first).
inline constexpr lexicon_entry phrase_lexicon[] = {
    // taking and letting go
    lexicon_entry{"pick up", "grasp"}, lexicon_entry{"take hold", "grasp"}, lexicon_entry{"get hold", "grasp"},
    lexicon_entry{"grab hold", "grasp"}, lexicon_entry{"lay hold", "grasp"}, lexicon_entry{"hold on", "hold"},
    lexicon_entry{"hold onto", "hold"}, lexicon_entry{"let go", "release"}, lexicon_entry{"give up", "release"},
    lexicon_entry{"throw away", "put bin"}, lexicon_entry{"throw out", "put bin"},
    lexicon_entry{"get rid", "put bin"},
    // hands
    lexicon_entry{"both hand", "bimanual"}, lexicon_entry{"two hand", "bimanual"},
    lexicon_entry{"both arm", "bimanual"}, lexicon_entry{"two arm", "bimanual"},
    lexicon_entry{"two handed", "bimanual"}, lexicon_entry{"each hand", "bimanual"},
    lexicon_entry{"either hand", "bimanual"}, lexicon_entry{"one hand", "unimanual"},
    lexicon_entry{"single hand", "unimanual"}, lexicon_entry{"one handed", "unimanual"},
    lexicon_entry{"single handed", "unimanual"}, lexicon_entry{"one arm", "unimanual"},
    lexicon_entry{"hand over", "handover"}, lexicon_entry{"pass over", "handover"},
    lexicon_entry{"switch hand", "handover"}, lexicon_entry{"swap hand", "handover"},
    lexicon_entry{"change hand", "handover"}, lexicon_entry{"to the other hand", "handover other hand"},
    lexicon_entry{"into the other hand", "handover other hand"}, lexicon_entry{"between hand", "handover hand"},
    lexicon_entry{"from one hand", "handover hand"},
    // timing
    lexicon_entry{"at once", "simultaneous"}, lexicon_entry{"same time", "simultaneous"},
    // devices and verbs with particles
    lexicon_entry{"turn on", "activate"}, lexicon_entry{"turn off", "activate"},
    lexicon_entry{"switch on", "activate"}, lexicon_entry{"switch off", "activate"},
    lexicon_entry{"power on", "activate"}, lexicon_entry{"slide out", "pull out"},
    lexicon_entry{"draw out", "pull out"}, lexicon_entry{"top up", "fill"}, lexicon_entry{"flip up", "lift up"},
    lexicon_entry{"flip open", "lift open"},
    // places and things
    lexicon_entry{"on top", "onto"}, lexicon_entry{"out of", "out"}, lexicon_entry{"in front", ""},
    lexicon_entry{"next to", "beside"}, lexicon_entry{"trash can", "bin"}, lexicon_entry{"garbage can", "bin"},
    lexicon_entry{"waste can", "bin"}, lexicon_entry{"rubbish can", "bin"}, lexicon_entry{"trash bin", "bin"},
    lexicon_entry{"garbage bin", "bin"}, lexicon_entry{"waste bin", "bin"}, lexicon_entry{"rubbish bin", "bin"},
    lexicon_entry{"recycling bin", "bin"}, lexicon_entry{"waste basket", "bin"},
    lexicon_entry{"watering can", "container watering"}, lexicon_entry{"flower pot", "plant"},
    lexicon_entry{"plant pot", "plant"}, lexicon_entry{"lunch box", "item box"},
    lexicon_entry{"door knob", "door knob"}, lexicon_entry{"door handle", "door handle"},
    lexicon_entry{"coffee machine", "machine coffee"}, lexicon_entry{"coffee maker", "machine coffee"},
    lexicon_entry{"espresso machine", "machine coffee"}, lexicon_entry{"shopping cart", "cart"},
    lexicon_entry{"shopping trolley", "cart"}, lexicon_entry{"power strip", "receiver"},
    lexicon_entry{"display case", "cabinet enclosure"}, lexicon_entry{"washing machine", "machine enclosure"},
    lexicon_entry{"counter top", "surface"},
};

/// Single lemmas: manipulation verbs to primitives and their kin, household nouns to the object
/// categories skills are written with, stop words to nothing.
inline constexpr lexicon_entry word_lexicon[] = {
    // grasp
    lexicon_entry{"grab", "grasp"}, lexicon_entry{"grasp", "grasp"}, lexicon_entry{"grip", "grasp"},
    lexicon_entry{"seize", "grasp"}, lexicon_entry{"clutch", "grasp"}, lexicon_entry{"clasp", "grasp"},
    lexicon_entry{"snatch", "grasp"}, lexicon_entry{"catch", "grasp"}, lexicon_entry{"pick", "grasp"},
    lexicon_entry{"take", "grasp"}, lexicon_entry{"get", "grasp"}, lexicon_entry{"fetch", "grasp"},
    lexicon_entry{"retrieve", "grasp"}, lexicon_entry{"collect", "grasp"}, lexicon_entry{"obtain", "grasp"},
    lexicon_entry{"acquire", "grasp"},
    // hold, support, carry
    lexicon_entry{"hold", "hold"}, lexicon_entry{"keep", "hold"}, lexicon_entry{"support", "support"},
    lexicon_entry{"steady", "support"}, lexicon_entry{"stabilize", "support"}, lexicon_entry{"stabilise", "support"},
    lexicon_entry{"brace", "support"}, lexicon_entry{"secure", "support"}, lexicon_entry{"carry", "carry"},
    lexicon_entry{"transport", "carry"}, lexicon_entry{"haul", "carry"}, lexicon_entry{"lug", "carry"},
    lexicon_entry{"bring", "carry"}, lexicon_entry{"move", "carry"},
    // put, insert, release
    lexicon_entry{"put", "put"}, lexicon_entry{"place", "put"}, lexicon_entry{"set", "put"},
    lexicon_entry{"lay", "put"}, lexicon_entry{"drop", "put"}, lexicon_entry{"deposit", "put"},
    lexicon_entry{"rest", "put"}, lexicon_entry{"position", "put"}, lexicon_entry{"stow", "put"},
    lexicon_entry{"store", "put"}, lexicon_entry{"load", "put"}, lexicon_entry{"stack", "put"},
    lexicon_entry{"throw", "put"}, lexicon_entry{"toss", "put"}, lexicon_entry{"dump", "put"},
    lexicon_entry{"discard", "put bin"}, lexicon_entry{"dispose", "put bin"}, lexicon_entry{"insert", "insert"},
    lexicon_entry{"plug", "insert"}, lexicon_entry{"slot", "slot"}, lexicon_entry{"fit", "insert"},
    lexicon_entry{"release", "release"}, lexicon_entry{"unhand", "release"},
    // press, push, pull, lift, rotate
    lexicon_entry{"press", "press"}, lexicon_entry{"hit", "press"}, lexicon_entry{"click", "press"},
    lexicon_entry{"depress", "press"}, lexicon_entry{"punch", "press"}, lexicon_entry{"poke", "press"},
    lexicon_entry{"push", "push"}, lexicon_entry{"shove", "push"}, lexicon_entry{"nudge", "push"},
    lexicon_entry{"roll", "push"}, lexicon_entry{"wheel", "push"}, lexicon_entry{"propel", "push"},
    lexicon_entry{"pull", "pull"}, lexicon_entry{"tug", "pull"}, lexicon_entry{"yank", "pull"},
    lexicon_entry{"draw", "pull"}, lexicon_entry{"drag", "pull"}, lexicon_entry{"lift", "lift"},
    lexicon_entry{"raise", "lift"}, lexicon_entry{"hoist", "lift"}, lexicon_entry{"elevate", "lift"},
    lexicon_entry{"flip", "lift"}, lexicon_entry{"lower", "down"}, lexicon_entry{"rotate", "rotate"},
    lexicon_entry{"turn", "rotate"}, lexicon_entry{"twist", "rotate"}, lexicon_entry{"spin", "rotate"},
    lexicon_entry{"crank", "rotate"}, lexicon_entry{"wind", "rotate"}, lexicon_entry{"screw", "rotate screw"},
    lexicon_entry{"tighten", "rotate screw"}, lexicon_entry{"unscrew", "rotate unscrew"},
    lexicon_entry{"loosen", "rotate unscrew"},
    // pour, fill
    lexicon_entry{"pour", "pour"}, lexicon_entry{"tip", "pour"}, lexicon_entry{"tilt", "pour"},
    lexicon_entry{"decant", "pour"}, lexicon_entry{"empty", "pour"}, lexicon_entry{"spill", "pour"},
    lexicon_entry{"serve", "pour"}, lexicon_entry{"dispense", "pour"}, lexicon_entry{"fill", "fill"},
    lexicon_entry{"refill", "fill"},
    // open, close, slide, hand over
    lexicon_entry{"open", "open"}, lexicon_entry{"unlatch", "open"}, lexicon_entry{"unlock", "open"},
    lexicon_entry{"uncover", "open lid"}, lexicon_entry{"uncap", "open lid"}, lexicon_entry{"unseal", "open"},
    lexicon_entry{"close", "close"}, lexicon_entry{"shut", "close"}, lexicon_entry{"seal", "close"},
    lexicon_entry{"slide", "slide"}, lexicon_entry{"pass", "handover"}, lexicon_entry{"handover", "handover"},
    lexicon_entry{"activate", "activate"}, lexicon_entry{"start", "activate"},
    // portable items and containers
    lexicon_entry{"item", "item"}, lexicon_entry{"object", "item"}, lexicon_entry{"thing", "item"},
    lexicon_entry{"something", "item"}, lexicon_entry{"article", "item"}, lexicon_entry{"product", "item"},
    lexicon_entry{"goods", "item"}, lexicon_entry{"stuff", "item"}, lexicon_entry{"snack", "item"},
    lexicon_entry{"drink", "item"}, lexicon_entry{"beverage", "item"}, lexicon_entry{"food", "item"},
    lexicon_entry{"grocery", "item"}, lexicon_entry{"groceries", "item"}, lexicon_entry{"package", "item"},
    lexicon_entry{"parcel", "item"}, lexicon_entry{"apple", "item"}, lexicon_entry{"fruit", "item"},
    lexicon_entry{"toy", "item"}, lexicon_entry{"book", "item"}, lexicon_entry{"phone", "item"},
    lexicon_entry{"plate", "item"}, lexicon_entry{"dish", "item"}, lexicon_entry{"utensil", "item"},
    lexicon_entry{"spoon", "item"}, lexicon_entry{"fork", "item"}, lexicon_entry{"tool", "item"},
    lexicon_entry{"charger", "item"}, lexicon_entry{"cable", "item"}, lexicon_entry{"key", "item"},
    lexicon_entry{"wrapper", "trash item"}, lexicon_entry{"trash", "trash item"}, lexicon_entry{"garbage", "trash item"},
    lexicon_entry{"rubbish", "trash item"}, lexicon_entry{"waste", "trash item"}, lexicon_entry{"litter", "trash item"},
    lexicon_entry{"junk", "trash item"}, lexicon_entry{"bag", "item container"},
    lexicon_entry{"container", "container"}, lexicon_entry{"vessel", "container"},
    lexicon_entry{"receptacle", "container"}, lexicon_entry{"bottle", "container item"},
    lexicon_entry{"jug", "container item"}, lexicon_entry{"pitcher", "container item"},
    lexicon_entry{"kettle", "container item"}, lexicon_entry{"teapot", "container item"},
    lexicon_entry{"pot", "container item"}, lexicon_entry{"cup", "container item"},
    lexicon_entry{"mug", "container item"}, lexicon_entry{"glass", "container item"},
    lexicon_entry{"tumbler", "container item"}, lexicon_entry{"bowl", "container item"},
    lexicon_entry{"jar", "container item"}, lexicon_entry{"flask", "container item"},
    lexicon_entry{"carafe", "container item"}, lexicon_entry{"thermos", "container item"},
    lexicon_entry{"can", "container item"}, lexicon_entry{"canister", "container item"},
    lexicon_entry{"tin", "container item"}, lexicon_entry{"carton", "container item"},
    lexicon_entry{"basket", "container"}, lexicon_entry{"box", "box container"}, lexicon_entry{"crate", "box container"},
    lexicon_entry{"case", "box container"}, lexicon_entry{"bin", "bin"}, lexicon_entry{"dustbin", "bin"},
    lexicon_entry{"wastebasket", "bin"}, lexicon_entry{"trashcan", "bin"},
    // parts
    lexicon_entry{"lid", "lid"}, lexicon_entry{"cap", "lid"}, lexicon_entry{"cover", "lid"},
    lexicon_entry{"stopper", "lid"}, lexicon_entry{"cork", "lid"}, lexicon_entry{"door", "door"},
    lexicon_entry{"gate", "door"}, lexicon_entry{"hatch", "door"}, lexicon_entry{"flap", "door"},
    lexicon_entry{"panel", "door"}, lexicon_entry{"drawer", "drawer"}, lexicon_entry{"button", "button"},
    lexicon_entry{"switch", "button"}, lexicon_entry{"keypad", "button"}, lexicon_entry{"knob", "knob"},
    lexicon_entry{"doorknob", "door knob"}, lexicon_entry{"dial", "knob"}, lexicon_entry{"valve", "knob"},
    lexicon_entry{"handle", "handle"}, lexicon_entry{"handlebar", "handle"}, lexicon_entry{"bar", "handle"},
    lexicon_entry{"rail", "handle"}, lexicon_entry{"lever", "lever"}, lexicon_entry{"spout", "spout"},
    lexicon_entry{"nozzle", "spout"}, lexicon_entry{"socket", "slot"}, lexicon_entry{"outlet", "slot"},
    lexicon_entry{"port", "slot"}, lexicon_entry{"hole", "slot"}, lexicon_entry{"keyhole", "slot"},
    lexicon_entry{"opening", "opening"}, lexicon_entry{"side", "side"}, lexicon_entry{"edge", "side"},
    lexicon_entry{"rim", "side"}, lexicon_entry{"hand", "hand"}, lexicon_entry{"arm", "hand"},
    lexicon_entry{"palm", "hand"}, lexicon_entry{"bimanual", "bimanual"}, lexicon_entry{"unimanual", "unimanual"},
    // places, furniture, appliances
    lexicon_entry{"table", "surface"}, lexicon_entry{"counter", "surface"}, lexicon_entry{"countertop", "surface"},
    lexicon_entry{"shelf", "surface"}, lexicon_entry{"desk", "surface"}, lexicon_entry{"surface", "surface"},
    lexicon_entry{"bench", "surface"}, lexicon_entry{"floor", "surface"}, lexicon_entry{"worktop", "surface"},
    lexicon_entry{"tabletop", "surface"}, lexicon_entry{"tray", "surface"},
    lexicon_entry{"fridge", "fridge enclosure"}, lexicon_entry{"refrigerator", "fridge enclosure"},
    lexicon_entry{"freezer", "fridge enclosure"}, lexicon_entry{"cooler", "fridge enclosure"},
    lexicon_entry{"microwave", "microwave enclosure"}, lexicon_entry{"oven", "oven enclosure"},
    lexicon_entry{"dishwasher", "dishwasher enclosure"}, lexicon_entry{"cabinet", "cabinet enclosure"},
    lexicon_entry{"cupboard", "cabinet enclosure"}, lexicon_entry{"closet", "cabinet enclosure"},
    lexicon_entry{"wardrobe", "cabinet enclosure"}, lexicon_entry{"locker", "cabinet enclosure"},
    lexicon_entry{"safe", "cabinet enclosure"}, lexicon_entry{"showcase", "cabinet enclosure"},
    lexicon_entry{"stove", "stove"}, lexicon_entry{"cooker", "stove"}, lexicon_entry{"hob", "stove"},
    lexicon_entry{"machine", "machine"}, lexicon_entry{"maker", "machine"}, lexicon_entry{"appliance", "machine"},
    lexicon_entry{"dispenser", "machine"}, lexicon_entry{"faucet", "faucet"}, lexicon_entry{"tap", "faucet"},
    lexicon_entry{"spigot", "faucet"}, lexicon_entry{"sink", "faucet"}, lexicon_entry{"cart", "cart"},
    lexicon_entry{"trolley", "cart"}, lexicon_entry{"stroller", "cart"}, lexicon_entry{"pram", "cart"},
    lexicon_entry{"wheelbarrow", "cart"}, lexicon_entry{"buggy", "cart"}, lexicon_entry{"plant", "plant"},
    lexicon_entry{"flower", "plant"}, lexicon_entry{"flowerpot", "plant"}, lexicon_entry{"garden", "plant"},
    lexicon_entry{"seedling", "plant"}, lexicon_entry{"herb", "plant"},
    // directions and relations
    lexicon_entry{"in", "into"}, lexicon_entry{"into", "into"}, lexicon_entry{"inside", "into"},
    lexicon_entry{"within", "into"}, lexicon_entry{"on", "onto"}, lexicon_entry{"onto", "onto"},
    lexicon_entry{"upon", "onto"}, lexicon_entry{"atop", "onto"}, lexicon_entry{"out", "out"},
    lexicon_entry{"outside", "out"}, lexicon_entry{"under", "under"}, lexicon_entry{"underneath", "under"},
    lexicon_entry{"beneath", "under"}, lexicon_entry{"below", "under"}, lexicon_entry{"up", "up"},
    lexicon_entry{"upward", "up"}, lexicon_entry{"upwards", "up"}, lexicon_entry{"down", "down"},
    lexicon_entry{"downward", "down"}, lexicon_entry{"downwards", "down"}, lexicon_entry{"off", "off"},
    lexicon_entry{"away", "away"}, lexicon_entry{"aside", "aside"}, lexicon_entry{"sideways", "aside"},
    lexicon_entry{"beside", "beside"},
    // counting and continuity
    lexicon_entry{"two", "two"}, lexicon_entry{"2", "two"}, lexicon_entry{"both", "two"},
    lexicon_entry{"pair", "two"}, lexicon_entry{"couple", "two"}, lexicon_entry{"other", "other"},
    lexicon_entry{"another", "other"}, lexicon_entry{"second", "other"}, lexicon_entry{"while", "while"},
    lexicon_entry{"whilst", "while"}, lexicon_entry{"still", "while"}, lexicon_entry{"already", "while"},
    lexicon_entry{"meanwhile", "while"}, lexicon_entry{"during", "while"},
    lexicon_entry{"simultaneously", "simultaneous"}, lexicon_entry{"together", "simultaneous"},
    // stop words and filler
    lexicon_entry{"a", ""}, lexicon_entry{"an", ""}, lexicon_entry{"the", ""}, lexicon_entry{"this", ""},
    lexicon_entry{"that", ""}, lexicon_entry{"these", ""}, lexicon_entry{"those", ""}, lexicon_entry{"it", ""},
    lexicon_entry{"its", ""}, lexicon_entry{"their", ""}, lexicon_entry{"them", ""}, lexicon_entry{"his", ""},
    lexicon_entry{"her", ""}, lexicon_entry{"my", ""}, lexicon_entry{"your", ""}, lexicon_entry{"our", ""},
    lexicon_entry{"of", ""}, lexicon_entry{"to", ""}, lexicon_entry{"for", ""}, lexicon_entry{"by", ""},
    lexicon_entry{"with", ""}, lexicon_entry{"use", ""}, lexicon_entry{"using", ""}, lexicon_entry{"and", ""}, lexicon_entry{"or", ""},
    lexicon_entry{"then", ""}, lexicon_entry{"so", ""}, lexicon_entry{"as", ""}, lexicon_entry{"at", ""},
    lexicon_entry{"be", ""}, lexicon_entry{"is", ""}, lexicon_entry{"are", ""}, lexicon_entry{"was", ""},
    lexicon_entry{"you", ""}, lexicon_entry{"we", ""}, lexicon_entry{"i", ""}, lexicon_entry{"they", ""},
    lexicon_entry{"one", ""}, lexicon_entry{"some", ""}, lexicon_entry{"any", ""}, lexicon_entry{"just", ""},
    lexicon_entry{"from", ""}, lexicon_entry{"toward", ""}, lexicon_entry{"towards", ""}, lexicon_entry{"over", ""},
    lexicon_entry{"back", ""}, lexicon_entry{"again", ""}, lexicon_entry{"until", ""}, lexicon_entry{"way", ""},
    lexicon_entry{"there", ""}, lexicon_entry{"here", ""}, lexicon_entry{"which", ""}, lexicon_entry{"what", ""},
    lexicon_entry{"s", ""}, lexicon_entry{"do", ""}, lexicon_entry{"make", ""}, lexicon_entry{"need", ""},
    lexicon_entry{"will", ""}, lexicon_entry{"should", ""}, lexicon_entry{"must", ""}, lexicon_entry{"gently", ""},
    lexicon_entry{"carefully", ""}, lexicon_entry{"slowly", ""}, lexicon_entry{"firmly", ""},
    lexicon_entry{"right", ""}, lexicon_entry{"left", ""}, lexicon_entry{"now", ""}, lexicon_entry{"first", ""},
    lexicon_entry{"next", ""}, lexicon_entry{"very", ""}, lexicon_entry{"also", ""},
};

/// Irregular inflections, mapped to the lemma the lexicons use.
inline constexpr lexicon_entry irregular_forms[] = {
    lexicon_entry{"took", "take"},     lexicon_entry{"taken", "take"},   lexicon_entry{"held", "hold"},
    lexicon_entry{"kept", "keep"},     lexicon_entry{"brought", "bring"}, lexicon_entry{"caught", "catch"},
    lexicon_entry{"threw", "throw"},   lexicon_entry{"thrown", "throw"}, lexicon_entry{"drew", "draw"},
    lexicon_entry{"drawn", "draw"},    lexicon_entry{"got", "get"},      lexicon_entry{"gotten", "get"},
    lexicon_entry{"shelves", "shelf"}, lexicon_entry{"knives", "knife"}, lexicon_entry{"leaves", "leaf"},
    lexicon_entry{"laid", "lay"},      lexicon_entry{"spun", "spin"},    lexicon_entry{"wound", "wind"},
    lexicon_entry{"gave", "give"},     lexicon_entry{"given", "give"},   lexicon_entry{"let", "let"},
    lexicon_entry{"lying", "lay"},     lexicon_entry{"emptied", "empty"}, lexicon_entry{"doing", "do"},
    lexicon_entry{"being", "be"},      lexicon_entry{"were", "be"},      lexicon_entry{"has", "have"},
    lexicon_entry{"had", "have"},
};

/// True when `w` is a lemma some lexicon knows (a word entry, a word of a phrase, or an irregular target).
[[nodiscard]] constexpr bool is_known_lemma(std::string_view w) noexcept {
  for (const auto& e : word_lexicon)
    if (e.from == w) return true;
  for (const auto& e : irregular_forms)
    if (e.to == w) return true;
  for (const auto& e : phrase_lexicon) {
    std::string_view p = e.from;
    while (!p.empty()) {
      const std::size_t sp = p.find(' ');
      if (p.substr(0, sp) == w) return true;
      if (sp == std::string_view::npos) break;
      p.remove_prefix(sp + 1);
    }
  }
  return false;
}

/// `w` without a doubled final consonant ("grabb" -> "grab"), or `w`.
[[nodiscard]] inline std::string undouble(std::string w) {
  const std::size_t n = w.size();
  if (n >= 2 && w[n - 1] == w[n - 2] && std::string_view("aeioulsz").find(w[n - 1]) == std::string_view::npos)
    w.pop_back();
  return w;
}

/// The lemma of a lower-case word: the first of the word, its irregular form, and its forms with
/// plural, -ing and -ed endings removed that a lexicon knows; otherwise a light suffix stem.
[[nodiscard]] inline std::string lemma(std::string_view word) {
  const std::string w(word);
  if (is_known_lemma(w)) return w;
  for (const auto& e : irregular_forms)
    if (e.from == w) return std::string(e.to);
  auto ends = [&](std::string_view s) { return w.size() > s.size() && w.compare(w.size() - s.size(), s.size(), s) == 0; };
  const std::size_t n = w.size();
  std::vector<std::string> candidates;
  if (ends("ies") && n > 4) candidates.push_back(w.substr(0, n - 3) + "y");
  if (ends("ves") && n > 4) candidates.push_back(w.substr(0, n - 3) + "f");
  if (ends("es") && n > 3) candidates.push_back(w.substr(0, n - 2));
  if (ends("s") && !ends("ss") && n > 3) candidates.push_back(w.substr(0, n - 1));
  if (ends("ing") && n >= 5) {
    const std::string b = w.substr(0, n - 3);
    candidates.push_back(b);
    candidates.push_back(b + "e");
    candidates.push_back(undouble(b));
  }
  if (ends("ed") && n > 4) {
    const std::string b = w.substr(0, n - 2);
    candidates.push_back(b);
    candidates.push_back(b + "e");
    candidates.push_back(undouble(b));
  }
  if (ends("ied") && n > 4) candidates.push_back(w.substr(0, n - 3) + "y");
  for (const std::string& c : candidates)
    if (is_known_lemma(c)) return c;
  // Not in the lexicon: a light, fixed stem so that inflections of unknown words still meet.
  if (ends("ies") && n > 4) return w.substr(0, n - 3) + "y";
  if (ends("s") && !ends("ss") && !ends("us") && !ends("is") && n > 3) return w.substr(0, n - 1);
  if (ends("ing") && n > 5) return undouble(w.substr(0, n - 3));
  if (ends("ed") && n > 4) return undouble(w.substr(0, n - 2));
  return w;
}

/// The lower-case ASCII words of `text` (letters and digits; anything else separates words).
[[nodiscard]] inline std::vector<std::string> split_words(std::string_view text) {
  std::vector<std::string> words;
  std::string cur;
  for (char ch : text) {
    char c = ch;
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9')) {
      cur += c;
    } else if (!cur.empty()) {
      words.push_back(std::move(cur));
      cur.clear();
    }
  }
  if (!cur.empty()) words.push_back(std::move(cur));
  return words;
}

/// Tokens that say little about which skill is meant.
[[nodiscard]] constexpr bool is_generic_token(std::string_view t) noexcept {
  for (std::string_view g : {"item", "hand", "side", "into", "onto", "out", "under", "up", "down", "off", "away",
                             "aside", "beside", "simultaneous", "opening"})
    if (g == t) return true;
  return false;
}

/// Action tokens: what a skill does, which matters more than what it is done to (skills are
/// object-neutral).
[[nodiscard]] constexpr bool is_action_token(std::string_view t) noexcept {
  for (std::string_view a : {"grasp", "hold", "support", "carry", "put", "insert", "release", "press", "push", "pull",
                             "lift", "rotate", "screw", "unscrew", "pour", "fill", "open", "close", "slide",
                             "handover", "activate"})
    if (a == t) return true;
  return false;
}

/// FNV-1a (64-bit) of a one-character kind tag and `text`, seeded, then avalanche-mixed.
[[nodiscard]] constexpr std::uint64_t feature_hash(char kind, std::string_view text, std::uint64_t seed) noexcept {
  std::uint64_t h = 14695981039346656037ull ^ (seed * 0x9E3779B97F4A7C15ull);
  auto mix = [&](unsigned char c) {
    h ^= c;
    h *= 1099511628211ull;
  };
  mix(static_cast<unsigned char>(kind));
  for (char c : text) mix(static_cast<unsigned char>(c));
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ull;
  h ^= h >> 33;
  return h;
}

} // namespace detail::hashing

/// One normalized token of a text, as the hashing embedder sees it.
struct EmbedderToken {
  std::string text;   ///< the canonical token ("grasp", "door", "bimanual", ...)
  std::string lemma;  ///< the word (or phrase) of the text it came from, lemmatized
  float weight = 0.f; ///< its weight in the embedding
};

/// The built-in offline embedder: words are lower-cased, split, lemmatized, mapped through a fixed
/// lexicon of manipulation vocabulary (multi-word phrases first) to canonical tokens, stop words
/// dropped; the canonical tokens, their consecutive pairs and the character n-grams of each word
/// are hashed with a seeded FNV-1a into `dimension` signed buckets; the sum is L2-normalized.
/// Deterministic across runs and platforms; no network, no model file.
class HashingEmbedder {
 public:
  /// An embedder with the default options (512 dimensions).
  HashingEmbedder() = default;
  /// An embedder with `options`; a dimension of 0 is raised to 1.
  explicit HashingEmbedder(HashingEmbedderOptions options) : options_(options) {
    if (options_.dimension == 0) options_.dimension = 1;
  }

  /// The length of every embedding.
  [[nodiscard]] std::size_t dimension() const noexcept { return options_.dimension; }
  /// The options in use.
  [[nodiscard]] const HashingEmbedderOptions& options() const noexcept { return options_; }

  /// The canonical tokens of `text` in order, with their weights (what `embed` hashes, before
  /// pairs and character n-grams are added).
  [[nodiscard]] std::vector<EmbedderToken> tokens(std::string_view text) const {
    std::vector<std::string> lemmas;
    for (const std::string& w : detail::hashing::split_words(text)) lemmas.push_back(detail::hashing::lemma(w));
    std::vector<EmbedderToken> out;
    std::size_t i = 0;
    while (i < lemmas.size()) {
      // The longest phrase starting here.
      std::size_t best_len = 0;
      std::string_view best_to;
      for (const auto& e : detail::hashing::phrase_lexicon) {
        std::size_t len = 0, k = i;
        std::string_view p = e.from;
        bool ok = true;
        while (!p.empty()) {
          const std::size_t sp = p.find(' ');
          const std::string_view part = p.substr(0, sp);
          if (k >= lemmas.size() || lemmas[k] != part) {
            ok = false;
            break;
          }
          ++k;
          ++len;
          if (sp == std::string_view::npos) break;
          p.remove_prefix(sp + 1);
        }
        if (ok && len > best_len) {
          best_len = len;
          best_to = e.to;
        }
      }
      if (best_len > 0) {
        std::string phrase;
        for (std::size_t k = i; k < i + best_len; ++k) phrase += (k > i ? " " : "") + lemmas[k];
        emit(best_to, phrase, out);
        i += best_len;
        continue;
      }
      const std::string& l = lemmas[i];
      bool found = false;
      for (const auto& e : detail::hashing::word_lexicon) {
        if (e.from == l) {
          emit(e.to, l, out);
          found = true;
          break;
        }
      }
      // Unknown words stand for themselves; single letters ("container B") carry no meaning.
      if (!found && (l.size() > 1 || (l[0] >= '0' && l[0] <= '9'))) emit(l, l, out);
      ++i;
    }
    // Pushing a button is pressing it.
    bool button = false;
    for (const auto& t : out) button = button || t.text == "button";
    if (button)
      for (auto& t : out)
        if (t.text == "push") t.text = "press";
    return out;
  }

  /// The L2-normalized embedding of `text` (all zeros when the text has no content word).
  [[nodiscard]] std::vector<float> embed(std::string_view text) const {
    std::vector<float> v(options_.dimension, 0.f);
    const std::vector<EmbedderToken> toks = tokens(text);
    const std::uint64_t seed = options_.seed;
    auto add = [&](char kind, std::string_view feature, float weight) {
      const std::uint64_t h = detail::hashing::feature_hash(kind, feature, seed);
      const std::size_t index = static_cast<std::size_t>(h % options_.dimension);
      v[index] += (h >> 63) ? -weight : weight;
    };
    const EmbedderToken* prev = nullptr;
    for (const EmbedderToken& t : toks) {
      if (t.weight <= 0.f) continue;
      add('w', t.text, t.weight);
      if (prev) add('b', prev->text + " " + t.text, options_.bigram_weight);
      prev = &t;
    }
    // The surface lemma of a mapped word, and the character n-grams of every content lemma.
    const std::string* last_lemma = nullptr;
    for (const EmbedderToken& t : toks) {
      if (t.weight <= 0.f || (last_lemma && *last_lemma == t.lemma)) continue;
      last_lemma = &t.lemma;
      if (t.lemma != t.text && t.lemma.find(' ') == std::string::npos) add('l', t.lemma, options_.surface_word_weight);
      add_char_ngrams(t.lemma, add);
    }
    float norm = 0.f;
    for (float x : v) norm += x * x;
    if (norm > 0.f) {
      const float inv = 1.0f / std::sqrt(norm);
      for (float& x : v) x *= inv;
    }
    return v;
  }

  /// One embedding per text, in order.
  [[nodiscard]] std::vector<std::vector<float>> embed_batch(std::span<const std::string> texts) const {
    std::vector<std::vector<float>> out;
    out.reserve(texts.size());
    for (const std::string& t : texts) out.push_back(embed(t));
    return out;
  }

 private:
  void emit(std::string_view to, const std::string& lemma, std::vector<EmbedderToken>& out) const {
    std::string_view rest = to;
    while (!rest.empty()) {
      const std::size_t sp = rest.find(' ');
      const std::string_view tok = rest.substr(0, sp);
      if (!tok.empty()) {
        float w = options_.word_weight;
        if (detail::hashing::is_action_token(tok)) w = options_.action_weight;
        else if (detail::hashing::is_generic_token(tok)) w = options_.generic_word_weight;
        out.push_back(EmbedderToken{std::string(tok), lemma, w});
      }
      if (sp == std::string_view::npos) break;
      rest.remove_prefix(sp + 1);
    }
  }

  template <class Add>
  void add_char_ngrams(const std::string& lemma, Add& add) const {
    const std::size_t lo = options_.char_ngram_min, hi = options_.char_ngram_max;
    if (lo == 0 || hi < lo || options_.char_ngram_weight <= 0.f) return;
    const std::string padded = "<" + lemma + ">";
    std::size_t count = 0;
    for (std::size_t n = lo; n <= hi; ++n)
      if (padded.size() >= n) count += padded.size() - n + 1;
    if (count == 0) return;
    const float w = options_.char_ngram_weight / std::sqrt(static_cast<float>(count));
    for (std::size_t n = lo; n <= hi; ++n)
      for (std::size_t i = 0; i + n <= padded.size(); ++i) add('c', std::string_view(padded).substr(i, n), w);
  }

  HashingEmbedderOptions options_{};
};

static_assert(Embedder<HashingEmbedder>);
static_assert(BatchEmbedder<HashingEmbedder>);

} // namespace bimanual
