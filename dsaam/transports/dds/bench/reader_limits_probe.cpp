// SPDX-License-Identifier: MIT
// Probe of Cyclone DDS' own backpressure (README, "Why credits"): can a RELIABLE KEEP_ALL
// reader with RESOURCE_LIMITS max_samples = Q hold its writer back, losslessly, with no
// credit of ours? A writer process writes N envelopes as fast as it can; a reader process
// takes them one by one as fast as it can, checking the sequence. Prints how long the
// writes took, what the reader got and rejected, and whether the writer saw every sample
// acknowledged.
//   dsaam_dds_reader_limits_probe [Q=3] [N=2000] [DOMAIN=201]
#include <dds/dds.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "dsaam/dds/dds_config.hpp"
#include "dsaam_dds.h"

namespace {

dds_entity_t endpoint(int domain, bool reader, int q) {
  dsaam::dds::DdsOptions o;
  o.domain = static_cast<std::uint32_t>(domain);
  const std::string config = dsaam::dds::cyclone_config(o);
  if (dds_create_domain(o.domain, config.c_str()) < 0) std::exit(2);
  const dds_entity_t p = dds_create_participant(o.domain, nullptr, nullptr);
  const dds_entity_t t = dds_create_topic(p, &dsaam_dds_Envelope_desc, "probe", nullptr, nullptr);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_resource_limits(qos, q, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  const dds_entity_t e =
      reader ? dds_create_reader(p, t, qos, nullptr) : dds_create_writer(p, t, qos, nullptr);
  dds_delete_qos(qos);
  if (e < 0) std::exit(2);
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  const int q = argc > 1 ? std::atoi(argv[1]) : 3;
  const int n = argc > 2 ? std::atoi(argv[2]) : 2000;
  const int domain = argc > 3 ? std::atoi(argv[3]) : 201;
  const pid_t reader = fork();
  if (reader == 0) {
    const dds_entity_t r = endpoint(domain, true, q);
    void* sample[1] = {nullptr};
    dds_sample_info_t info;
    std::uint64_t next = 0;
    const dds_time_t t0 = dds_time();
    while (next < static_cast<std::uint64_t>(n) && dds_time() - t0 < DDS_SECS(10)) {
      const dds_return_t k = dds_take(r, sample, &info, 1, 1);
      if (k > 0) {
        if (info.valid_data) {
          const auto* e = static_cast<const dsaam_dds_Envelope*>(sample[0]);
          if (e->seq != next)
            std::printf("reader: got #%llu, expected #%llu\n",
                        static_cast<unsigned long long>(e->seq),
                        static_cast<unsigned long long>(next));
          next = e->seq + 1;
        }
        dds_return_loan(r, sample, k);
      } else {
        dds_sleepfor(DDS_USECS(20));
      }
    }
    dds_sample_rejected_status_t rej;
    dds_get_sample_rejected_status(r, &rej);
    std::printf("reader: took %llu of %d in %.2f s, %u samples rejected\n",
                static_cast<unsigned long long>(next), n, (dds_time() - t0) * 1e-9,
                rej.total_count);
    std::fflush(stdout);
    _exit(0);
  }
  const dds_entity_t w = endpoint(domain, false, q);
  dds_publication_matched_status_t m{};
  while (m.current_count == 0) {
    dds_get_publication_matched_status(w, &m);
    dds_sleepfor(DDS_MSECS(10));
  }
  dsaam_dds_Envelope e{};
  e.next = 1;
  const dds_time_t t0 = dds_time();
  for (int i = 0; i < n; ++i) {
    e.seq = static_cast<std::uint64_t>(i);
    if (dds_write(w, &e) != DDS_RETCODE_OK) std::printf("writer: write #%d failed\n", i);
  }
  std::printf("writer: %d written in %.3f s with max_samples = %d at the reader\n", n,
              (dds_time() - t0) * 1e-9, q);
  const dds_return_t acked = dds_wait_for_acks(w, DDS_SECS(5));
  std::printf("writer: every sample acknowledged within 5 s: %s\n",
              acked == DDS_RETCODE_OK ? "yes" : dds_strretcode(acked));
  std::fflush(stdout);
  waitpid(reader, nullptr, 0);
  return 0;
}
