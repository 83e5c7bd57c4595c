// SPDX-License-Identifier: MIT
#include "dds_entities.hpp"

#include <algorithm>
#include <stdexcept>

namespace dsaam::dds {

namespace {

dds_qos_t* reliable_keep_all(std::int32_t max_samples) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_resource_limits(q, max_samples, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return q;
}

}  // namespace

std::string retcode(dds_return_t rc) {
  return dds_strretcode(rc);
}

dds_entity_t must(dds_entity_t e, const std::string& what) {
  if (e < 0) throw std::runtime_error(what + ": " + retcode(e));
  return e;
}

std::string endpoint_tag(const std::string& node, std::uint64_t topology) {
  return node + "@" + std::to_string(topology);
}

dds_entity_t endpoint(dds_entity_t participant, dds_entity_t topic, bool reader,
                      std::int32_t max_samples, const std::string& tag, const dds_listener_t* wake,
                      const std::string& what) {
  dds_qos_t* q = reliable_keep_all(max_samples);
  dds_qset_userdata(q, tag.data(), tag.size());
  const dds_entity_t e = reader ? dds_create_reader(participant, topic, q, wake)
                                : dds_create_writer(participant, topic, q, nullptr);
  dds_delete_qos(q);
  return must(e, what);
}

std::set<std::string> matched_tags(dds_entity_t entity, bool reader) {
  dds_instance_handle_t handles[64];
  const dds_return_t n = reader ? dds_get_matched_publications(entity, handles, 64)
                                : dds_get_matched_subscriptions(entity, handles, 64);
  std::set<std::string> tags;
  for (dds_return_t k = 0; k < std::min<dds_return_t>(n, 64); ++k) {
    dds_builtintopic_endpoint_t* ep = reader
                                          ? dds_get_matched_publication_data(entity, handles[k])
                                          : dds_get_matched_subscription_data(entity, handles[k]);
    if (!ep) continue;  // gone meanwhile
    void* data = nullptr;
    std::size_t size = 0;
    if (ep->qos && dds_qget_userdata(ep->qos, &data, &size) && data)
      tags.insert(std::string(static_cast<const char*>(data), size));
    dds_free(data);
    dds_builtintopic_free_endpoint(ep);
  }
  return tags;
}

}  // namespace dsaam::dds
