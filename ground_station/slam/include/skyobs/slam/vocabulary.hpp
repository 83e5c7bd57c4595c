// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace skyobs::slam {

/// One 256-bit ORB descriptor.
using Descriptor = std::array<std::uint8_t, 32>;
/// A bag of words: word id -> tf-idf weight, L1-normalised (DBoW2's BowVector).
using BowVector = std::map<int, double>;
/// Keypoint indices grouped by the vocabulary node they fall under at a fixed level
/// (DBoW2's FeatureVector): node id -> keypoint indices in increasing order.
using FeatureVector = std::map<int, std::vector<int>>;

/// Parameters of the vocabulary training.
struct VocabularyConfig {
  int branching = 10;      // [-] k of the k-majority clustering at each node
  int depth = 4;           // [-] levels below the root (at most branching^depth words)
  int iterations = 8;      // [-] Lloyd iterations per node
  std::uint64_t seed = 1;  // [-] k-means++ seeding

  /// @throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// A vocabulary tree of binary words (Nister & Stewenius 2006; Galvez-Lopez & Tardos 2012,
/// DBoW2, the place recognition of ORB-SLAM): a tree of ORB descriptors built by
/// hierarchical k-majority clustering (k-means with the Hamming distance, whose centroid is
/// the bitwise majority of the cluster), whose leaves are the words. Each word carries its
/// inverse document frequency over the training images,
///   idf_i = ln(N / n_i)     (N images, n_i of them containing word i),
/// which is also the landmark's "global saliency" of the error model: a word
/// common to every image says nothing about the place.
///
/// An image becomes a bag of words with tf-idf weights w_i = (n_id / n_d) idf_i (n_id
/// features of the image in word i out of n_d), L1-normalised, and two bags are compared
/// with DBoW2's L1 score s(v, w) = 1 - 0.5 |v - w|_1, in [0, 1].
///
/// Stored as a small binary file (see save()); the crop mission's vocabulary is trained by
/// slam_train_vocabulary on rendered crop fields and committed (default_vocabulary_path()).
class Vocabulary {
 public:
  /// Trains on the descriptors of a set of images (one vector per image, the documents of
  /// the idf). Deterministic: a function of the input and config (a seeded mt19937_64 picks
  /// the k-means++ seeds; every loop runs in a fixed order).
  /// @throws std::invalid_argument if config is invalid or there are no descriptors.
  static Vocabulary train(const std::vector<std::vector<Descriptor>>& images,
                          const VocabularyConfig& config = VocabularyConfig{});
  /// @throws std::runtime_error naming the file if it cannot be read or is malformed.
  static Vocabulary load(const std::string& path);
  /// Binary format, little-endian: "SKYBOW01", u32 branching, u32 depth, u32 number of
  /// nodes; then per node in order (root first, the children of a node contiguous): u32
  /// index of its first child (0 for a leaf), u8 number of children, 32 descriptor bytes,
  /// f32 idf (0 for an inner node).
  /// @throws std::runtime_error naming the file if it cannot be written.
  void save(const std::string& path) const;

  int branching() const { return branching_; }
  int depth() const { return depth_; }
  int num_words() const { return static_cast<int>(word_nodes_.size()); }
  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  bool empty() const { return nodes_.empty(); }

  /// The word of a descriptor (descent to the nearest child at every level); if node is not
  /// null it receives the id of the ancestor of that word at `level` (1 = children of the
  /// root; a leaf above that level is its own ancestor).
  int word(const std::uint8_t* d, int level = 0, int* node = nullptr) const;
  /// [-] idf_i of a word (0 for an out-of-range id).
  double idf(int word) const;
  /// [-] The global saliency of a descriptor: the idf of its word.
  double saliency(const std::uint8_t* d) const { return idf(word(d)); }

  /// Bag of words of an image's descriptors (CV_8UC1, 32 bytes a row); if fv is not null it
  /// receives the feature vector at `fv_level` levels below the root.
  BowVector transform(const cv::Mat& descriptors, FeatureVector* fv = nullptr,
                      int fv_level = 2) const;
  /// DBoW2's L1 score of two L1-normalised bags, in [0, 1] (1: same bag).
  static double score(const BowVector& a, const BowVector& b);

 private:
  struct Node {
    Descriptor descriptor{};
    std::uint32_t first_child = 0;  // 0: leaf
    std::uint8_t children = 0;
    int word = -1;     // leaves only
    float idf = 0.0f;  // leaves only
  };
  void index_words();

  int branching_ = 0;
  int depth_ = 0;
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> word_nodes_;  // word id -> node index
};

/// The vocabulary committed with the source (ground_station/slam/data/orb_vocabulary.bin).
std::string default_vocabulary_path();

/// The inverted index of the keyframes' bags of words (ORB-SLAM's KeyFrameDatabase): for
/// each word, the keyframes whose bag holds it, so that a query touches only the keyframes
/// sharing a word with it.
class PlaceDatabase {
 public:
  void add(long keyframe, const BowVector& bow);
  void erase(long keyframe);
  std::size_t size() const { return bows_.size(); }

  struct Candidate {
    long keyframe = -1;
    int common_words = 0;
    double score = 0.0;  // [-] Vocabulary::score with the query
  };
  /// Keyframes sharing at least min_common_ratio x (the largest number of shared words)
  /// words with the query (ORB-SLAM's 0.8), those in `exclude` left out, scored, by
  /// increasing keyframe id.
  std::vector<Candidate> query(const BowVector& bow, const std::vector<long>& exclude,
                               double min_common_ratio = 0.8) const;
  /// The bag stored for a keyframe (empty if none).
  const BowVector& bow(long keyframe) const;

 private:
  struct Posting {
    long keyframe;
    double weight;  // the word's weight in the keyframe's bag
  };
  std::map<int, std::vector<Posting>> inverted_;  // word -> keyframes, increasing ids
  std::map<long, BowVector> bows_;
};

}  // namespace skyobs::slam
