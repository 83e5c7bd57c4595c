// SPDX-License-Identifier: MIT
// The strict reader of YAML files (config::Section): what it reads, and that every refusal
// names the file, the section path and the key, with what was expected.
#include "skyobs/config/yaml_section.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace skyobs::config {
namespace {

using ::testing::HasSubstr;

// The message read_text(text, "m.yaml", read) fails with.
std::string error_of(const std::string& text, const std::function<void(Section&)>& read) {
  try {
    read_text(text, "m.yaml", read);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

struct Values {
  bool flag = false;
  int count = -1;
  std::uint64_t seed = 0;
  float scale = 0.0f;
  double ratio = 0.0;
  std::string name = "unset";
  std::vector<double> list;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

void read_values(Section& top, Values& v) {
  Section s = top.section("s");
  s.read("flag", v.flag);
  s.read("count", v.count);
  s.read("seed", v.seed);
  s.read("scale", v.scale);
  s.read("ratio", v.ratio, in_closed(0.0, 0.95));
  s.read("name", v.name);
  s.read("list", v.list, at_least(0.0));
  s.read_vector("p", v.p, "[x, y, z]");
}

TEST(YamlSectionTest, ReadsEveryTypeAndKeepsWhatIsAbsent) {
  Values v;
  read_text(
      "s: {flag: true, count: 7, seed: 18446744073709551615, scale: 1.25, ratio: 0.5,"
      " name: ring, list: [1, 2.5], p: [1, 2, 3]}\n",
      "m.yaml", [&](Section& top) { read_values(top, v); });
  EXPECT_TRUE(v.flag);
  EXPECT_EQ(v.count, 7);
  EXPECT_EQ(v.seed, std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(v.scale, 1.25f);
  EXPECT_EQ(v.ratio, 0.5);
  EXPECT_EQ(v.name, "ring");
  EXPECT_EQ(v.list, (std::vector<double>{1.0, 2.5}));
  EXPECT_EQ(v.p, Eigen::Vector3d(1, 2, 3));

  Values d;
  read_text("s: {count: 3}\n", "m.yaml", [&](Section& top) { read_values(top, d); });
  EXPECT_EQ(d.count, 3);
  EXPECT_EQ(d.name, "unset");
  EXPECT_EQ(d.ratio, 0.0);
  // An absent section, a section without a value and an empty file read as empty.
  for (const char* text : {"", "s:\n", "s: {}\n", "other: 1\n"}) {
    bool present = true;
    const std::string error = error_of(text, [&](Section& top) {
      Section s = top.section("s");
      present = s.present();
      top.take("other");
    });
    EXPECT_EQ(error, "(no error)") << text;
    EXPECT_EQ(present, std::string(text) == "s: {}\n") << text;
  }
}

TEST(YamlSectionTest, UnknownKeysAreErrorsNamingFileSectionAndKey) {
  auto values = [](Section& top) {
    Values v;
    read_values(top, v);
  };
  EXPECT_EQ(error_of("s: {count: 1, cuont: 2}\n", values),
            "m.yaml: s.cuont: unknown key (known: count, flag, list, name, p, ratio, scale, "
            "seed)");
  EXPECT_EQ(error_of("s: {}\nt: 1\n", values), "m.yaml: t: unknown key (known: s)");
  // In a section of a section, and in a mapping of a list.
  EXPECT_EQ(error_of("a: {b: {c: 1, d: 2}}\n",
                     [](Section& top) {
                       int c = 0;
                       top.section("a").section("b").read("c", c);
                     }),
            "m.yaml: a.b.d: unknown key (known: c)");
  EXPECT_EQ(error_of("a: {l: [{x: 1}, {x: 2, y: 3}]}\n",
                     [](Section& top) {
                       List l = top.section("a").list("l");
                       for (std::size_t i = 0; i < l.size(); ++i) {
                         double x = 0.0;
                         l.section(i).read("x", x);
                       }
                     }),
            "m.yaml: a.l[1].y: unknown key (known: x)");
  // The first unknown key in the file's order.
  EXPECT_THAT(error_of("z: 1\ns: {zz: 1}\n", values), HasSubstr("m.yaml: z: unknown key"));
  // A section read by two readers knows the keys of both.
  EXPECT_EQ(error_of("camera: {width: 8, rate_hz: 32}\n",
                     [](Section& top) {
                       int width = 0;
                       double rate = 0.0;
                       top.section("camera").read("width", width);
                       top.section("camera").read("rate_hz", rate);
                     }),
            "(no error)");
  // A section nobody reads a key of.
  EXPECT_EQ(error_of("s: {a: 1}\n", [](Section& top) { top.section("s"); }),
            "m.yaml: s.a: unknown key (this section takes no key)");
}

// A key given twice (which yaml-cpp would read as its first value, losing the second)
// is an error naming it and the line of the second, at the top and in a section.
TEST(YamlSectionTest, KeysGivenTwiceAreErrors) {
  auto values = [](Section& top) {
    Values v;
    read_values(top, v);
  };
  EXPECT_EQ(error_of("s: {count: 1}\n# more\ns: {count: 2}\n", values),
            "m.yaml: s: given twice (line 3)");
  EXPECT_EQ(error_of("s:\n  count: 1\n  seed: 2\n  count: 3\n", values),
            "m.yaml: s.count: given twice (line 4)");
}

TEST(YamlSectionTest, WrongTypesAreErrorsSayingWhatWasExpected) {
  auto values = [](Section& top) {
    Values v;
    read_values(top, v);
  };
  EXPECT_EQ(error_of("s: {flag: maybe}\n", values),
            "m.yaml: s.flag: malformed value 'maybe', expected true or false");
  EXPECT_EQ(error_of("s: {count: 2.5}\n", values),
            "m.yaml: s.count: malformed value '2.5', expected an integer");
  EXPECT_EQ(error_of("s: {seed: -3}\n", values),
            "m.yaml: s.seed: malformed value '-3', expected an integer >= 0");
  EXPECT_EQ(error_of("s: {ratio: abc}\n", values),
            "m.yaml: s.ratio: malformed value 'abc', expected a number");
  EXPECT_EQ(error_of("s: {ratio: [1]}\n", values),
            "m.yaml: s.ratio: malformed value '[1]', expected a number");
  EXPECT_EQ(error_of("s: {ratio:}\n", values),
            "m.yaml: s.ratio: malformed value 'null', expected a number");
  EXPECT_EQ(error_of("s: {name: {a: 1}}\n", values),
            "m.yaml: s.name: malformed value '{a: 1}', expected a string");
  EXPECT_EQ(error_of("s: {list: 3}\n", values),
            "m.yaml: s.list: malformed value '3', expected a list of numbers");
  EXPECT_EQ(error_of("s: {list: [1, x]}\n", values),
            "m.yaml: s.list[1]: malformed value 'x', expected a number");
  EXPECT_EQ(error_of("s: {p: [1, 2]}\n", values),
            "m.yaml: s.p: malformed value '[1, 2]', expected [x, y, z] (3 numbers)");
  EXPECT_EQ(error_of("s: {p: [1, 2, z]}\n", values),
            "m.yaml: s.p: malformed value '[1, 2, z]', expected [x, y, z] (3 numbers)");
  EXPECT_EQ(error_of("s: 5\n", values), "m.yaml: s: expected a mapping, got '5'");
  EXPECT_EQ(error_of("[1, 2]\n", values), "m.yaml: expected a mapping, got '[1, 2]'");
  EXPECT_EQ(error_of("l: {a: 1}\n", [](Section& top) { top.list("l"); }),
            "m.yaml: l: expected a list, got '{a: 1}'");
  EXPECT_EQ(error_of("l:\n", [](Section& top) { top.list("l"); }),
            "m.yaml: l: expected a list, got 'null'");
  EXPECT_EQ(error_of("l: [1]\n", [](Section& top) { top.list("l").section(0); }),
            "m.yaml: l[0]: expected a mapping, got '1'");
}

TEST(YamlSectionTest, OutOfRangeValuesAreErrorsSayingTheRange) {
  auto values = [](Section& top) {
    Values v;
    read_values(top, v);
  };
  EXPECT_EQ(error_of("s: {ratio: 1.5}\n", values), "m.yaml: s.ratio: 1.5, expected in [0, 0.95]");
  EXPECT_EQ(error_of("s: {ratio: .nan}\n", values), "m.yaml: s.ratio: .nan, expected in [0, 0.95]");
  EXPECT_EQ(error_of("s: {list: [1, -2]}\n", values), "m.yaml: s.list[1]: -2, expected >= 0");
  EXPECT_EQ(error_of("s: {p: [1, .inf, 0]}\n", values),
            "m.yaml: s.p[1]: .inf, expected a finite number");
  EXPECT_EQ(error_of("n: 0\n",
                     [](Section& top) {
                       int n = 1;
                       top.read("n", n, positive());
                     }),
            "m.yaml: n: 0, expected > 0");
}

TEST(YamlSectionTest, LimitsSayWhatTheyHold) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(positive().text(), "> 0");
  EXPECT_EQ(at_least(8).text(), ">= 8");
  EXPECT_EQ(in_closed(0, 1.0 / 625.0).text(), "in [0, 0.0016]");
  EXPECT_EQ(in_open(0, 170).text(), "in (0, 170)");
  EXPECT_EQ(in_closed_open(0, 1).text(), "in [0, 1)");
  EXPECT_EQ(in_open_closed(0, 1).text(), "in (0, 1]");
  EXPECT_EQ(finite().text(), "a finite number");
  EXPECT_TRUE(in_open_closed(0, 1).contains(1.0));
  EXPECT_FALSE(in_open_closed(0, 1).contains(0.0));
  EXPECT_FALSE(in_closed_open(0, 1).contains(1.0));
  EXPECT_FALSE(positive().contains(inf));
  EXPECT_FALSE(finite().contains(-inf));
  EXPECT_FALSE(finite().contains(std::nan("")));
  EXPECT_TRUE((Limits{0.0, inf, true, false}).contains(inf));  // an interval that takes +inf
}

TEST(YamlSectionTest, RequiredKeysAreErrorsWhenMissing) {
  EXPECT_EQ(error_of("s: {}\n",
                     [](Section& top) {
                       std::uint64_t seed = 0;
                       top.section("s").require("seed", seed, "an integer >= 0 seeds the cloud");
                     }),
            "m.yaml: s.seed: missing key (an integer >= 0 seeds the cloud)");
  EXPECT_EQ(error_of("s: {seed: 0}\n",
                     [](Section& top) {
                       int seed = 0;
                       top.section("s").require("seed", seed, positive(), "the seed");
                     }),
            "m.yaml: s.seed: 0, expected > 0");
}

TEST(YamlSectionTest, ValidateAndTakeGiveThePlace) {
  EXPECT_EQ(error_of("s: {a: 1}\n",
                     [](Section& top) {
                       Section s = top.section("s");
                       int a = 0;
                       s.read("a", a);
                       s.validate([] { throw std::invalid_argument("a and b disagree"); });
                     }),
            "m.yaml: s: a and b disagree");
  // A taken key is read elsewhere, as a file of its own.
  YAML::Node taken;
  EXPECT_EQ(error_of("w: {seed: 1, x: 2}\n", [&](Section& top) { taken = top.take("w"); }),
            "(no error)");
  EXPECT_EQ(error_of("w: {seed: 1, x: 2}\n",
                     [&](Section&) {
                       read_node(taken, "m.yaml", "w", [](Section& w) {
                         int seed = 0;
                         w.read("seed", seed);
                       });
                     }),
            "m.yaml: w.x: unknown key (known: seed)");
  EXPECT_EQ(error_of("", [](Section& top) { throw top.error("", "empty"); }), "m.yaml: empty");
}

TEST(YamlSectionTest, FilesThatCannotBeReadNameThemselves) {
  EXPECT_THAT(error_of("a: [1\n", [](Section&) {}), HasSubstr("m.yaml: not valid YAML: "));
  try {
    read_file("/nonexistent/m.yaml", [](Section&) {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/m.yaml: cannot read the file");
  }
}

}  // namespace
}  // namespace skyobs::config
