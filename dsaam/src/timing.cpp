// SPDX-License-Identifier: MIT
#include "dsaam/timing.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "dsaam/pacing.hpp"

namespace dsaam {

namespace {

constexpr std::size_t kExact = 32;  // values below are their own bucket
constexpr std::size_t kSub = 16;    // buckets per power of two above
constexpr std::size_t kBuckets = kExact + (64 - 5) * kSub;

// "1.234 ms", "56.7 us": a lateness for people.
std::string duration_text(std::int64_t ns) {
  char buf[48];
  const double a = std::fabs(static_cast<double>(ns));
  if (a >= 1e9)
    std::snprintf(buf, sizeof buf, "%.3f s", static_cast<double>(ns) * 1e-9);
  else if (a >= 1e6)
    std::snprintf(buf, sizeof buf, "%.3f ms", static_cast<double>(ns) * 1e-6);
  else
    std::snprintf(buf, sizeof buf, "%.1f us", static_cast<double>(ns) * 1e-3);
  return buf;
}

// A JSON string literal.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

// A JSON number: every digit of a finite double; null otherwise (JSON has no NaN).
std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The members common to a flow's and to the totals' JSON object.
std::string flow_members(const FlowTiming& f) {
  std::ostringstream os;
  os << "\"messages\": " << f.on_time + f.late + f.dropped << ", \"on_time\": " << f.on_time
     << ", \"late\": " << f.late << ", \"dropped\": " << f.dropped
     << ", \"dropped_max_lateness_ns\": " << f.dropped_max_ns
     << ", \"lateness_ns\": {\"p50\": " << f.lateness.quantile_ns(0.5)
     << ", \"p99\": " << f.lateness.quantile_ns(0.99) << ", \"max\": " << f.lateness.max_ns()
     << ", \"mean\": " << number(f.lateness.mean_ns()) << "}";
  return os.str();
}

std::string flow_line(const FlowTiming& f) {
  std::ostringstream os;
  os << "on_time=" << f.on_time << " late=" << f.late << " dropped=" << f.dropped
     << " lateness p50=" << duration_text(f.lateness.quantile_ns(0.5))
     << " p99=" << duration_text(f.lateness.quantile_ns(0.99))
     << " max=" << duration_text(f.lateness.max_ns());
  return os.str();
}

}  // namespace

// ---------------------------------------------------------------- histogram

std::size_t LatenessHistogram::bucket(std::uint64_t v) {
  if (v < kExact) return static_cast<std::size_t>(v);
  const int e = 63 - __builtin_clzll(v);  // >= 5
  const std::size_t sub = static_cast<std::size_t>(v >> (e - 4)) & (kSub - 1);
  return kExact + static_cast<std::size_t>(e - 5) * kSub + sub;
}

std::uint64_t LatenessHistogram::upper(std::size_t b) {
  if (b < kExact) return b;
  const std::size_t e = (b - kExact) / kSub + 5, sub = (b - kExact) % kSub;
  const std::uint64_t lower = static_cast<std::uint64_t>(kSub + sub) << (e - 4);
  return lower + ((std::uint64_t{1} << (e - 4)) - 1);
}

void LatenessHistogram::add(std::int64_t ns) {
  const std::uint64_t v = ns > 0 ? static_cast<std::uint64_t>(ns) : 0;
  if (buckets_.empty()) buckets_.assign(kBuckets, 0);
  ++buckets_[bucket(v)];
  ++count_;
  sum_ += v;
  max_ = std::max<std::int64_t>(max_, static_cast<std::int64_t>(v));
}

void LatenessHistogram::merge(const LatenessHistogram& other) {
  if (other.count_ == 0) return;
  if (buckets_.empty()) buckets_.assign(kBuckets, 0);
  for (std::size_t b = 0; b < kBuckets; ++b) buckets_[b] += other.buckets_[b];
  count_ += other.count_;
  sum_ += other.sum_;
  max_ = std::max(max_, other.max_);
}

std::int64_t LatenessHistogram::quantile_ns(double q) const {
  if (count_ == 0) return 0;
  q = std::min(1.0, std::max(0.0, q));
  // The rank of the q-quantile, 1-based: the smallest value with at least q of the counts
  // at or below it.
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < kBuckets; ++b) {
    seen += buckets_[b];
    if (seen >= rank) return std::min<std::int64_t>(static_cast<std::int64_t>(upper(b)), max_);
  }
  return max_;
}

std::string LatenessHistogram::to_text() const {
  std::ostringstream os;
  os << count_ << " " << sum_ << " " << max_ << " ";
  bool first = true;
  for (std::size_t b = 0; b < buckets_.size(); ++b)
    if (buckets_[b] != 0) {
      os << (first ? "" : ",") << b << ":" << buckets_[b];
      first = false;
    }
  if (first) os << "-";
  return os.str();
}

bool LatenessHistogram::from_text(const std::string& text) {
  std::istringstream is(text);
  LatenessHistogram h;
  std::string list;
  if (!(is >> h.count_ >> h.sum_ >> h.max_ >> list)) return false;
  h.buckets_.assign(kBuckets, 0);
  std::uint64_t total = 0;
  if (list != "-") {
    std::istringstream ls(list);
    std::string item;
    while (std::getline(ls, item, ',')) {
      std::size_t b = 0;
      std::uint64_t n = 0;
      if (std::sscanf(item.c_str(), "%zu:%" SCNu64, &b, &n) != 2 || b >= kBuckets) return false;
      h.buckets_[b] += n;
      total += n;
    }
  }
  if (total != h.count_) return false;
  if (h.count_ == 0) h.buckets_.clear();
  *this = std::move(h);
  return true;
}

// ---------------------------------------------------------------- the run's timing

FlowTiming TimingStats::total(bool output) const {
  FlowTiming t;
  t.output = output;
  t.flow = output ? "outputs" : "inputs";
  for (const auto& n : nodes)
    for (const auto& f : n.flows) {
      if (f.output != output) continue;
      t.on_time += f.on_time;
      t.late += f.late;
      t.dropped += f.dropped;
      t.dropped_max_ns = std::max(t.dropped_max_ns, f.dropped_max_ns);
      t.lateness.merge(f.lateness);
    }
  return t;
}

std::int64_t TimingStats::start_skew_ns() const {
  std::int64_t lo = std::numeric_limits<std::int64_t>::max(),
               hi = std::numeric_limits<std::int64_t>::min();
  int n = 0;
  for (const auto& node : nodes) {
    if (!node.started) continue;
    lo = std::min(lo, node.first_lateness_ns);
    hi = std::max(hi, node.first_lateness_ns);
    ++n;
  }
  return n < 2 ? 0 : hi - lo;
}

std::string TimingStats::summary() const {
  std::ostringstream os;
  if (factor <= 0) return "timing: not paced\n";
  std::int64_t span = 0;
  for (const auto& n : nodes) span = std::max(span, n.last_event_ns);
  os << "timing: realtime factor " << pacing_factor_text(factor) << ", late beyond "
     << duration_text(static_cast<std::int64_t>(std::llround(late_threshold_s * 1e9)))
     << ", last event " << duration_text(span) << " after the epoch\n";
  os << "timing: emitted " << flow_line(total(true)) << "\n";
  os << "timing: consumed " << flow_line(total(false)) << "\n";
  os << "timing: start skew " << duration_text(start_skew_ns()) << " (first events of "
     << nodes.size() << " node(s) against their deadlines)\n";
  for (const auto& n : nodes)
    for (const auto& f : n.flows)
      os << "timing: node " << n.node << (f.output ? " emits " : " consumes ") << f.flow << " "
         << flow_line(f) << "\n";
  return os.str();
}

std::string TimingStats::to_json() const {
  std::ostringstream os;
  os << "{\n  \"factor\": " << number(factor) << ",\n  \"epoch_realtime_ns\": " << epoch_realtime_ns
     << ",\n  \"late_threshold_s\": " << number(late_threshold_s)
     << ",\n  \"start_skew_ns\": " << start_skew_ns() << ",\n  \"outputs\": {"
     << flow_members(total(true)) << "},\n  \"inputs\": {" << flow_members(total(false))
     << "},\n  \"nodes\": [";
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const NodeTiming& n = nodes[i];
    os << (i ? "," : "") << "\n    {\"node\": " << quoted(n.node)
       << ", \"started\": " << (n.started ? "true" : "false")
       << ", \"first_event_ns\": " << n.first_event_ns
       << ", \"first_lateness_ns\": " << n.first_lateness_ns
       << ", \"last_event_ns\": " << n.last_event_ns << ", \"flows\": [";
    for (std::size_t k = 0; k < n.flows.size(); ++k) {
      const FlowTiming& f = n.flows[k];
      os << (k ? "," : "") << "\n      {\"flow\": " << quoted(f.flow)
         << ", \"direction\": " << (f.output ? "\"emit\"" : "\"consume\"") << ", "
         << flow_members(f) << "}";
    }
    os << (n.flows.empty() ? "]}" : "\n    ]}");
  }
  os << (nodes.empty() ? "]\n}\n" : "\n  ]\n}\n");
  return os.str();
}

}  // namespace dsaam
