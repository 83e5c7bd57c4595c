// SPDX-License-Identifier: MIT
#include "skyobs/mission/flow_log.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include <lcm/eventlog.h>

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <tuple>

#include "dsaam/envelope.hpp"
#include "dsaam/identity.hpp"

namespace skyobs::mission {
namespace {

std::map<std::string, std::size_t> flow_index(const dsaam::Topology& topology) {
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < topology.flows().size(); ++i) index[topology.flows()[i].name] = i;
  return index;
}

void sort(const std::map<std::string, std::size_t>& index, std::vector<LogEvent>& events) {
  std::vector<std::size_t> flow(events.size());
  for (std::size_t i = 0; i < events.size(); ++i) {
    const auto it = index.find(events[i].channel);
    if (it == index.end()) {
      throw std::invalid_argument("flow log: channel '" + events[i].channel +
                                  "' is not a flow of the mission");
    }
    flow[i] = it->second;
  }
  std::vector<std::size_t> order(events.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::make_tuple(events[a].utime, flow[a], events[a].seq) <
           std::make_tuple(events[b].utime, flow[b], events[b].seq);
  });
  std::vector<LogEvent> sorted;
  sorted.reserve(events.size());
  for (std::size_t i : order) sorted.push_back(std::move(events[i]));
  events = std::move(sorted);
}

}  // namespace

FlowRecorder::FlowRecorder(const dsaam::Topology& topology)
    : topology_(topology),
      topology_id_(dsaam::topology_id(topology)),
      flow_index_(flow_index(topology)) {}

void FlowRecorder::record(const std::string& flow, const dsaam::Message& m) {
  const dsaam::FlowDesc& f = topology_.flow(flow);
  LogEvent e;
  e.utime = m.t;
  e.channel = flow;
  e.seq = m.seq;
  dsaam::encode_data(*f.codec, m, dsaam::hash_name(f.source), topology_id_, e.data);
  std::lock_guard<std::mutex> lock(mu_);
  events_.push_back(std::move(e));
}

std::vector<LogEvent> FlowRecorder::take_sorted() {
  std::vector<LogEvent> events;
  {
    std::lock_guard<std::mutex> lock(mu_);
    events.swap(events_);
  }
  sort(flow_index_, events);
  return events;
}

std::vector<LogEvent> FlowRecorder::take_sorted_before(dsaam::Time t) {
  std::vector<LogEvent> before;
  {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<LogEvent> rest;
    for (LogEvent& e : events_) (e.utime < t ? before : rest).push_back(std::move(e));
    events_.swap(rest);
  }
  sort(flow_index_, before);
  return before;
}

void sort_canonically(const dsaam::Topology& topology, std::vector<LogEvent>& events) {
  sort(flow_index(topology), events);
}

void write_lcm_log(const std::string& path, const std::vector<LogEvent>& events) {
  const std::string tmp = path + ".tmp";
  try {
    {
      LcmLogWriter log(tmp);
      for (const LogEvent& e : events) log.write(e);
      log.flush();
    }
    std::filesystem::rename(tmp, path);
  } catch (const std::exception& e) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error(path + ": the log was not written: " + e.what());
  }
}

LcmLogWriter::LcmLogWriter(const std::string& path)
    : path_(path), log_(lcm_eventlog_create(path.c_str(), "w")) {
  if (!log_) throw std::runtime_error(path + ": cannot create the LCM log");
}

LcmLogWriter::~LcmLogWriter() {
  lcm_eventlog_destroy(static_cast<lcm_eventlog_t*>(log_));
}

void LcmLogWriter::write(const LogEvent& e) {
  lcm_eventlog_event_t le{};
  le.eventnum = num_;
  le.timestamp = e.utime;
  le.channellen = static_cast<std::int32_t>(e.channel.size());
  le.datalen = static_cast<std::int32_t>(e.data.size());
  le.channel = const_cast<char*>(e.channel.c_str());
  le.data = const_cast<std::uint8_t*>(e.data.data());
  errno = 0;
  if (lcm_eventlog_write_event(static_cast<lcm_eventlog_t*>(log_), &le) != 0) {
    throw std::runtime_error(path_ + ": cannot write event " + std::to_string(le.eventnum) +
                             (errno != 0 ? std::string(": ") + std::strerror(errno) : ""));
  }
  ++num_;
}

void LcmLogWriter::flush() {
  errno = 0;
  if (std::fflush(static_cast<lcm_eventlog_t*>(log_)->f) != 0) {
    throw std::runtime_error(
        path_ + ": cannot write: " + (errno != 0 ? std::strerror(errno) : "write failed"));
  }
}

std::vector<LogEvent> read_lcm_log(const std::string& path) {
  std::unique_ptr<lcm_eventlog_t, void (*)(lcm_eventlog_t*)> log(
      lcm_eventlog_create(path.c_str(), "r"), lcm_eventlog_destroy);
  if (!log) throw std::runtime_error(path + ": cannot open the LCM log");
  std::vector<LogEvent> events;
  while (lcm_eventlog_event_t* le = lcm_eventlog_read_next_event(log.get())) {
    LogEvent e;
    e.utime = le->timestamp;
    e.channel.assign(le->channel, static_cast<std::size_t>(le->channellen));
    const auto* bytes = static_cast<const std::uint8_t*>(le->data);
    e.data.assign(bytes, bytes + le->datalen);
    const std::int64_t num = le->eventnum;
    lcm_eventlog_free_event(le);
    const auto h = dsaam::read_header(e.data.data(), e.data.size());
    if (!h) {
      throw std::runtime_error(path + ": event " + std::to_string(num) + " on '" + e.channel +
                               "' has no DSAAM header (not a skyobs mission log?)");
    }
    e.seq = static_cast<std::uint64_t>(h->seq);
    events.push_back(std::move(e));
  }
  return events;
}

}  // namespace skyobs::mission
