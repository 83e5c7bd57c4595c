// SPDX-License-Identifier: MIT
#include "skyobs/slam/vocabulary.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>

#include "skyobs/slam/frame.hpp"

#ifndef SKYOBS_SLAM_DATA_DIR
#error "SKYOBS_SLAM_DATA_DIR must be defined by the build"
#endif

namespace skyobs::slam {
namespace {

constexpr char kMagic[8] = {'S', 'K', 'Y', 'B', 'O', 'W', '0', '1'};

// Index of the nearest of `centres` (ties: the lowest index).
std::size_t nearest(const std::uint8_t* d, const std::vector<Descriptor>& centres) {
  std::size_t best = 0;
  int best_d = 257;
  for (std::size_t c = 0; c < centres.size(); ++c) {
    const int h = hamming(d, centres[c].data());
    if (h < best_d) {
      best_d = h;
      best = c;
    }
  }
  return best;
}

// The bitwise majority of a set of descriptors: the centroid of the Hamming k-means
// (each bit set when more than half of the members have it).
Descriptor majority(const std::vector<const Descriptor*>& members) {
  std::array<int, 256> ones{};
  for (const Descriptor* m : members) {
    for (int byte = 0; byte < 32; ++byte) {
      const std::uint8_t b = (*m)[static_cast<std::size_t>(byte)];
      if (b == 0) continue;
      for (int bit = 0; bit < 8; ++bit)
        ones[static_cast<std::size_t>(8 * byte + bit)] += (b >> bit) & 1;
    }
  }
  Descriptor out{};
  const int n = static_cast<int>(members.size());
  for (int k = 0; k < 256; ++k) {
    if (2 * ones[static_cast<std::size_t>(k)] > n)
      out[static_cast<std::size_t>(k / 8)] |= static_cast<std::uint8_t>(1u << (k % 8));
  }
  return out;
}

// k-majority clustering of `members` into at most k non-empty clusters: k-means++ seeding
// (Arthur & Vassilvitskii 2007: each new seed drawn with probability proportional to its
// squared distance to the nearest seed), then Lloyd iterations until the assignment is stable.
std::vector<std::vector<const Descriptor*>> cluster(const std::vector<const Descriptor*>& members,
                                                    int k, int iterations, std::mt19937_64* rng) {
  const std::size_t n = members.size();
  std::vector<Descriptor> centres;
  centres.push_back(*members[(*rng)() % n]);
  std::vector<std::uint64_t> d2(n, std::numeric_limits<std::uint64_t>::max());
  while (static_cast<int>(centres.size()) < k) {
    std::uint64_t sum = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto h = static_cast<std::uint64_t>(hamming(members[i]->data(), centres.back().data()));
      d2[i] = std::min(d2[i], h * h);
      sum += d2[i];
    }
    if (sum == 0) break;  // fewer distinct descriptors than k
    std::uint64_t r = (*rng)() % sum;
    std::size_t pick = 0;
    while (r >= d2[pick]) r -= d2[pick++];
    centres.push_back(*members[pick]);
  }
  std::vector<std::size_t> assignment(n, centres.size());
  std::vector<std::vector<const Descriptor*>> clusters;
  for (int it = 0; it < iterations; ++it) {
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t c = nearest(members[i]->data(), centres);
      changed = changed || c != assignment[i];
      assignment[i] = c;
    }
    clusters.assign(centres.size(), {});
    for (std::size_t i = 0; i < n; ++i) clusters[assignment[i]].push_back(members[i]);
    if (!changed) break;
    for (std::size_t c = 0; c < centres.size(); ++c) {
      if (!clusters[c].empty()) centres[c] = majority(clusters[c]);
    }
  }
  clusters.erase(
      std::remove_if(clusters.begin(), clusters.end(), [](const auto& c) { return c.empty(); }),
      clusters.end());
  return clusters;
}

template <typename T>
void put(std::ostream& out, T v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);
}

template <typename T>
T get(std::istream& in, const std::string& path) {
  T v{};
  if (!in.read(reinterpret_cast<char*>(&v), sizeof v))
    throw std::runtime_error("Vocabulary::load: " + path + " is truncated");
  return v;
}

}  // namespace

void VocabularyConfig::validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("VocabularyConfig: " + what);
  };
  if (branching < 2 || branching > 255)
    fail("branching " + std::to_string(branching) + ", expected in [2, 255]");
  if (depth < 1 || depth > 8) fail("depth " + std::to_string(depth) + ", expected in [1, 8]");
  if (iterations < 1) fail("iterations " + std::to_string(iterations) + ", expected >= 1");
}

Vocabulary Vocabulary::train(const std::vector<std::vector<Descriptor>>& images,
                             const VocabularyConfig& config) {
  config.validate();
  std::vector<const Descriptor*> all;
  for (const auto& image : images) {
    for (const Descriptor& d : image) all.push_back(&d);
  }
  if (all.empty()) throw std::invalid_argument("Vocabulary::train: no descriptors, expected some");
  Vocabulary v;
  v.branching_ = config.branching;
  v.depth_ = config.depth;
  std::mt19937_64 rng(config.seed);
  struct Pending {
    std::uint32_t node;
    int level;
    std::vector<const Descriptor*> members;
  };
  v.nodes_.push_back(Node{});
  v.nodes_[0].descriptor = majority(all);
  // Breadth first, so that the children of a node are contiguous and the file in level order.
  std::deque<Pending> queue;
  queue.push_back(Pending{0, 0, std::move(all)});
  while (!queue.empty()) {
    Pending p = std::move(queue.front());
    queue.pop_front();
    if (p.level >= config.depth || static_cast<int>(p.members.size()) <= config.branching)
      continue;  // a leaf
    auto clusters = cluster(p.members, config.branching, config.iterations, &rng);
    if (clusters.size() < 2) continue;
    const auto first = static_cast<std::uint32_t>(v.nodes_.size());
    v.nodes_[p.node].first_child = first;
    v.nodes_[p.node].children = static_cast<std::uint8_t>(clusters.size());
    for (std::size_t c = 0; c < clusters.size(); ++c) {
      Node child;
      child.descriptor = majority(clusters[c]);
      v.nodes_.push_back(child);
      queue.push_back(
          Pending{first + static_cast<std::uint32_t>(c), p.level + 1, std::move(clusters[c])});
    }
  }
  v.index_words();
  // idf_i = ln(N / n_i); a word no training image falls in (the descent can differ from the
  // clustering's assignment) gets the largest value, ln N.
  std::vector<int> documents(static_cast<std::size_t>(v.num_words()), 0);
  for (const auto& image : images) {
    std::set<int> words;
    for (const Descriptor& d : image) words.insert(v.word(d.data()));
    for (const int w : words) ++documents[static_cast<std::size_t>(w)];
  }
  const double n = static_cast<double>(images.size());
  for (int w = 0; w < v.num_words(); ++w) {
    const int nw = documents[static_cast<std::size_t>(w)];
    v.nodes_[v.word_nodes_[static_cast<std::size_t>(w)]].idf =
        static_cast<float>(std::log(n / std::max(nw, 1)));
  }
  return v;
}

void Vocabulary::index_words() {
  word_nodes_.clear();
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].first_child == 0) {
      nodes_[i].word = static_cast<int>(word_nodes_.size());
      word_nodes_.push_back(static_cast<std::uint32_t>(i));
    }
  }
}

void Vocabulary::save(const std::string& path) const {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("Vocabulary::save: cannot write " + path);
  out.write(kMagic, sizeof kMagic);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(branching_));
  put<std::uint32_t>(out, static_cast<std::uint32_t>(depth_));
  put<std::uint32_t>(out, static_cast<std::uint32_t>(nodes_.size()));
  for (const Node& n : nodes_) {
    put<std::uint32_t>(out, n.first_child);
    put<std::uint8_t>(out, n.children);
    out.write(reinterpret_cast<const char*>(n.descriptor.data()), 32);
    put<float>(out, n.idf);
  }
  if (!out) throw std::runtime_error("Vocabulary::save: error writing " + path);
}

Vocabulary Vocabulary::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("Vocabulary::load: cannot read " + path);
  char magic[sizeof kMagic];
  if (!in.read(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof kMagic) != 0) {
    throw std::runtime_error("Vocabulary::load: " + path +
                             " is not a vocabulary (expected the SKYBOW01 header)");
  }
  Vocabulary v;
  v.branching_ = static_cast<int>(get<std::uint32_t>(in, path));
  v.depth_ = static_cast<int>(get<std::uint32_t>(in, path));
  const auto n = get<std::uint32_t>(in, path);
  if (n == 0 || n > (1u << 24))
    throw std::runtime_error("Vocabulary::load: " + path + ": " + std::to_string(n) +
                             " nodes, expected 1 to 2^24");
  v.nodes_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    Node& node = v.nodes_[i];
    node.first_child = get<std::uint32_t>(in, path);
    node.children = get<std::uint8_t>(in, path);
    if (!in.read(reinterpret_cast<char*>(node.descriptor.data()), 32))
      throw std::runtime_error("Vocabulary::load: " + path + " is truncated");
    node.idf = get<float>(in, path);
    if (node.first_child != 0 && (node.first_child <= i || node.children == 0 ||
                                  std::uint64_t{node.first_child} + node.children > n)) {
      throw std::runtime_error("Vocabulary::load: " + path + ": node " + std::to_string(i) +
                               " has children out of range");
    }
  }
  v.index_words();
  return v;
}

int Vocabulary::word(const std::uint8_t* d, int level, int* node) const {
  std::uint32_t i = 0;
  int l = 0;
  if (node != nullptr) *node = 0;
  while (nodes_[i].first_child != 0) {
    const Node& n = nodes_[i];
    std::uint32_t best = n.first_child;
    int best_d = 257;
    for (std::uint32_t c = n.first_child; c < n.first_child + n.children; ++c) {
      const int h = hamming(d, nodes_[c].descriptor.data());
      if (h < best_d) {
        best_d = h;
        best = c;
      }
    }
    i = best;
    ++l;
    if (node != nullptr && l <= level) *node = static_cast<int>(i);
  }
  return nodes_[i].word;
}

double Vocabulary::idf(int word) const {
  if (word < 0 || word >= num_words()) return 0.0;
  return nodes_[word_nodes_[static_cast<std::size_t>(word)]].idf;
}

BowVector Vocabulary::transform(const cv::Mat& descriptors, FeatureVector* fv, int fv_level) const {
  BowVector bow;
  if (fv != nullptr) fv->clear();
  if (empty() || descriptors.empty()) return bow;
  for (int r = 0; r < descriptors.rows; ++r) {
    int node = 0;
    const int w = word(descriptors.ptr<std::uint8_t>(r), fv_level, &node);
    bow[w] += idf(w);  // tf x idf, tf normalised below with the whole vector
    if (fv != nullptr) (*fv)[node].push_back(r);
  }
  double sum = 0.0;
  for (const auto& [w, x] : bow) sum += x;
  if (sum > 0.0) {
    for (auto& [w, x] : bow) x /= sum;
  }
  return bow;
}

double Vocabulary::score(const BowVector& a, const BowVector& b) {
  // |v - w|_1 = sum |v_i| + sum |w_i| - sum_{common} (|v_i| + |w_i| - |v_i - w_i|), so with
  // L1-normalised vectors s = 1 - 0.5 |v - w|_1 = 0.5 sum_{common} (|v_i| + |w_i| - |v_i - w_i|).
  double s = 0.0;
  auto i = a.begin();
  auto j = b.begin();
  while (i != a.end() && j != b.end()) {
    if (i->first < j->first) {
      ++i;
    } else if (j->first < i->first) {
      ++j;
    } else {
      s += std::abs(i->second) + std::abs(j->second) - std::abs(i->second - j->second);
      ++i;
      ++j;
    }
  }
  return 0.5 * s;
}

std::string default_vocabulary_path() {
  return std::string(SKYOBS_SLAM_DATA_DIR) + "/orb_vocabulary.bin";
}

void PlaceDatabase::add(long keyframe, const BowVector& bow) {
  erase(keyframe);
  bows_[keyframe] = bow;
  for (const auto& [w, x] : bow) {
    auto& list = inverted_[w];
    const auto at = std::upper_bound(list.begin(), list.end(), keyframe,
                                     [](long kf, const Posting& p) { return kf < p.keyframe; });
    list.insert(at, Posting{keyframe, x});
  }
}

void PlaceDatabase::erase(long keyframe) {
  const auto it = bows_.find(keyframe);
  if (it == bows_.end()) return;
  for (const auto& [w, x] : it->second) {
    auto& list = inverted_[w];
    list.erase(std::remove_if(list.begin(), list.end(),
                              [&](const Posting& p) { return p.keyframe == keyframe; }),
               list.end());
  }
  bows_.erase(it);
}

const BowVector& PlaceDatabase::bow(long keyframe) const {
  static const BowVector kEmpty;
  const auto it = bows_.find(keyframe);
  return it == bows_.end() ? kEmpty : it->second;
}

std::vector<PlaceDatabase::Candidate> PlaceDatabase::query(const BowVector& bow,
                                                           const std::vector<long>& exclude,
                                                           double min_common_ratio) const {
  if (bows_.empty()) return {};
  // Counters indexed by keyframe id (ids are dense: one per keyframe made); a std::map of
  // counters would be most of the query's time on maps of hundreds of keyframes.
  const std::size_t ids = static_cast<std::size_t>(bows_.rbegin()->first) + 1;
  std::vector<int> common(ids, 0);
  for (const long kf : exclude) {
    if (kf >= 0 && static_cast<std::size_t>(kf) < ids) common[static_cast<std::size_t>(kf)] = -1;
  }
  // The score of Vocabulary::score, summed in the same order (by increasing word) from the
  // postings' weights, so the same bits without walking each candidate's bag.
  std::vector<double> sum(ids, 0.0);
  for (const auto& [w, x] : bow) {
    const auto it = inverted_.find(w);
    if (it == inverted_.end()) continue;
    for (const Posting& p : it->second) {
      const std::size_t kf = static_cast<std::size_t>(p.keyframe);
      if (common[kf] < 0) continue;
      ++common[kf];
      sum[kf] += std::abs(x) + std::abs(p.weight) - std::abs(x - p.weight);
    }
  }
  const int most = *std::max_element(common.begin(), common.end());
  std::vector<Candidate> out;
  for (std::size_t kf = 0; kf < ids; ++kf) {
    const int n = common[kf];
    if (n <= 0 || n < min_common_ratio * most) continue;
    out.push_back(Candidate{static_cast<long>(kf), n, 0.5 * sum[kf]});
  }
  return out;
}

}  // namespace skyobs::slam
