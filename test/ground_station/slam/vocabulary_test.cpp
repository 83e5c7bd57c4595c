// SPDX-License-Identifier: MIT
#include "skyobs/slam/vocabulary.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "skyobs/slam/frame.hpp"

namespace skyobs::slam {
namespace {

// Descriptors around `centres` random prototypes, each with a few of its 256 bits flipped:
// images of 50 features drawn from a subset of the prototypes.
struct Synthetic {
  std::vector<Descriptor> prototypes;
  std::vector<std::vector<Descriptor>> images;
};

Descriptor flip(Descriptor d, int bits, std::mt19937_64* rng) {
  for (int b = 0; b < bits; ++b) {
    const auto k = (*rng)() % 256;
    d[k / 8] ^= static_cast<std::uint8_t>(1u << (k % 8));
  }
  return d;
}

Synthetic synthetic(int prototypes, int images, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Synthetic s;
  for (int p = 0; p < prototypes; ++p) {
    Descriptor d;
    for (auto& b : d) b = static_cast<std::uint8_t>(rng() & 0xff);
    s.prototypes.push_back(d);
  }
  for (int i = 0; i < images; ++i) {
    std::vector<Descriptor> im;
    for (int k = 0; k < 50; ++k)
      im.push_back(flip(s.prototypes[rng() % s.prototypes.size()], 8, &rng));
    s.images.push_back(im);
  }
  return s;
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "/" + name;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

cv::Mat as_mat(const std::vector<Descriptor>& ds) {
  cv::Mat m(static_cast<int>(ds.size()), 32, CV_8UC1);
  for (std::size_t i = 0; i < ds.size(); ++i)
    std::copy(ds[i].begin(), ds[i].end(), m.ptr<std::uint8_t>(static_cast<int>(i)));
  return m;
}

TEST(SlamVocabularyTest, ClustersSeparatePrototypesIntoTheirOwnWords) {
  const Synthetic s = synthetic(40, 60, 3);
  VocabularyConfig c;
  c.branching = 8;
  c.depth = 3;
  const Vocabulary v = Vocabulary::train(s.images, c);
  EXPECT_GT(v.num_words(), 40);
  EXPECT_LE(v.num_words(), 512);
  // Prototypes 128 bits apart on average, noise of 8 bits: two noisy copies of one prototype
  // fall in the same word far more often than copies of different prototypes.
  std::mt19937_64 rng(99);
  int same = 0, collisions = 0;
  for (std::size_t p = 0; p < s.prototypes.size(); ++p) {
    same += v.word(flip(s.prototypes[p], 4, &rng).data()) ==
                    v.word(flip(s.prototypes[p], 4, &rng).data())
                ? 1
                : 0;
    const std::size_t q = (p + 1) % s.prototypes.size();
    collisions += v.word(s.prototypes[p].data()) == v.word(s.prototypes[q].data()) ? 1 : 0;
  }
  EXPECT_GE(same, 30);
  EXPECT_LE(collisions, 4);
}

TEST(SlamVocabularyTest, TrainingIsDeterministicAndTheFileRoundTrips) {
  const Synthetic s = synthetic(30, 40, 5);
  VocabularyConfig c;
  c.branching = 6;
  c.depth = 3;
  const Vocabulary a = Vocabulary::train(s.images, c);
  const Vocabulary b = Vocabulary::train(s.images, c);
  a.save(temp_path("voc_a.bin"));
  b.save(temp_path("voc_b.bin"));
  const std::string bytes = read_all(temp_path("voc_a.bin"));
  EXPECT_EQ(bytes, read_all(temp_path("voc_b.bin")));
  // 20 header bytes, 41 per node.
  EXPECT_EQ(bytes.size(), 20u + 41u * static_cast<std::size_t>(a.num_nodes()));
  const Vocabulary l = Vocabulary::load(temp_path("voc_a.bin"));
  EXPECT_EQ(l.num_words(), a.num_words());
  EXPECT_EQ(l.branching(), 6);
  EXPECT_EQ(l.depth(), 3);
  for (const auto& im : s.images) {
    for (const Descriptor& d : im) {
      ASSERT_EQ(l.word(d.data()), a.word(d.data()));
      ASSERT_EQ(l.idf(a.word(d.data())), static_cast<float>(a.idf(a.word(d.data()))));
    }
  }
  l.save(temp_path("voc_l.bin"));
  EXPECT_EQ(bytes, read_all(temp_path("voc_l.bin")));
}

TEST(SlamVocabularyTest, IdfIsTheLogOfTheInverseDocumentFrequency) {
  // One prototype in every image, the others in few: the common word has idf 0 (no saliency).
  Synthetic s = synthetic(30, 40, 8);
  std::mt19937_64 rng(1);
  Descriptor everywhere;
  for (auto& b : everywhere) b = static_cast<std::uint8_t>(rng() & 0xff);
  for (auto& im : s.images) im.push_back(everywhere);
  VocabularyConfig c;
  c.branching = 8;
  c.depth = 3;
  const Vocabulary v = Vocabulary::train(s.images, c);
  EXPECT_NEAR(v.saliency(everywhere.data()), 0.0, 1e-6);
  double most = 0.0;
  for (int w = 0; w < v.num_words(); ++w) {
    EXPECT_GE(v.idf(w), 0.0);
    EXPECT_LE(v.idf(w), std::log(40.0) + 1e-6);
    most = std::max(most, v.idf(w));
  }
  EXPECT_GT(most, 1.0);
  EXPECT_EQ(v.idf(-1), 0.0);
  EXPECT_EQ(v.idf(v.num_words()), 0.0);
}

TEST(SlamVocabularyTest, L1ScoreOfBagsOfWords) {
  const Synthetic s = synthetic(30, 40, 11);
  VocabularyConfig c;
  c.branching = 8;
  c.depth = 3;
  const Vocabulary v = Vocabulary::train(s.images, c);
  FeatureVector fv;
  const BowVector a = v.transform(as_mat(s.images[0]), &fv, 1);
  double sum = 0.0;
  for (const auto& [w, x] : a) sum += x;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  std::size_t grouped = 0;
  for (const auto& [node, idx] : fv) grouped += idx.size();
  EXPECT_EQ(grouped, s.images[0].size());
  EXPECT_NEAR(Vocabulary::score(a, a), 1.0, 1e-12);
  EXPECT_EQ(Vocabulary::score(a, BowVector{}), 0.0);
  const BowVector b = v.transform(as_mat(s.images[1]));
  const double ab = Vocabulary::score(a, b);
  EXPECT_GT(ab, 0.0);
  EXPECT_LT(ab, 1.0);
  EXPECT_DOUBLE_EQ(ab, Vocabulary::score(b, a));
  // Disjoint bags score 0 (DBoW2: 1 - 0.5 |a - b|_1 with |a - b|_1 = 2).
  EXPECT_EQ(Vocabulary::score(BowVector{{1, 0.5}, {2, 0.5}}, BowVector{{3, 1.0}}), 0.0);
  EXPECT_DOUBLE_EQ(Vocabulary::score(BowVector{{1, 0.5}, {2, 0.5}}, BowVector{{1, 1.0}}), 0.5);
}

TEST(SlamVocabularyTest, BadFilesAndConfigsThrowNamingTheProblem) {
  EXPECT_THROW(Vocabulary::load(temp_path("no_such_vocabulary.bin")), std::runtime_error);
  {
    std::ofstream out(temp_path("not_a_vocabulary.bin"), std::ios::binary);
    out << "hello world, this is not a vocabulary";
  }
  try {
    Vocabulary::load(temp_path("not_a_vocabulary.bin"));
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("SKYBOW01"), std::string::npos) << e.what();
  }
  const Synthetic s = synthetic(20, 20, 2);
  const Vocabulary v = Vocabulary::train(s.images);
  v.save(temp_path("voc_t.bin"));
  const std::string bytes = read_all(temp_path("voc_t.bin"));
  {
    std::ofstream out(temp_path("voc_truncated.bin"), std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  EXPECT_THROW(Vocabulary::load(temp_path("voc_truncated.bin")), std::runtime_error);
  VocabularyConfig c;
  c.branching = 1;
  EXPECT_THROW(Vocabulary::train(s.images, c), std::invalid_argument);
  EXPECT_THROW(Vocabulary::train({}, VocabularyConfig{}), std::invalid_argument);
}

TEST(SlamPlaceDatabaseTest, QueriesTouchTheKeyframesSharingWords) {
  PlaceDatabase db;
  db.add(3, BowVector{{1, 0.5}, {2, 0.5}});
  db.add(5, BowVector{{2, 0.5}, {7, 0.5}});
  db.add(9, BowVector{{8, 1.0}});
  EXPECT_EQ(db.size(), 3u);
  auto c = db.query(BowVector{{1, 0.4}, {2, 0.6}}, {});
  ASSERT_EQ(c.size(), 1u);  // keyframe 5 shares 1 word of the most shared 2 (< 80 %)
  EXPECT_EQ(c[0].keyframe, 3);
  EXPECT_EQ(c[0].common_words, 2);
  EXPECT_DOUBLE_EQ(c[0].score, 0.9);
  c = db.query(BowVector{{1, 0.4}, {2, 0.6}}, {3});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].keyframe, 5);
  db.erase(3);
  EXPECT_TRUE(db.bow(3).empty());
  c = db.query(BowVector{{1, 1.0}}, {});
  EXPECT_TRUE(c.empty());
}

// The committed vocabulary of the crop mission: small, and it tells places apart on a crop
// field it was not trained on (ground seed 101, the tests' area).
TEST(SlamVocabularyTest, CommittedVocabularyLoads) {
  const std::string path = default_vocabulary_path();
  const Vocabulary v = Vocabulary::load(path);
  EXPECT_EQ(v.branching(), 10);
  EXPECT_EQ(v.depth(), 4);
  EXPECT_GT(v.num_words(), 3000);
  EXPECT_LT(read_all(path).size(), 2u << 20);
}

}  // namespace
}  // namespace skyobs::slam
