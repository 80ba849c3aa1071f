/* SPDX-License-Identifier: MIT
 * An independent look at what a ROS 2 system would see on the wire: reads
 * Cyclone DDS's built-in DCPSPublication topic (discovery data, no project
 * code, no project IDL) for a few seconds and prints one line per writer:
 *   TOPIC TYPE RELIABILITY DURABILITY
 * usage: dds_topics DOMAIN SECONDS */
#include <dds/dds.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: dds_topics DOMAIN SECONDS\n");
    return 2;
  }
  const dds_entity_t pp = dds_create_participant((dds_domainid_t)atoi(argv[1]), NULL, NULL);
  if (pp < 0) {
    fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  const dds_entity_t rd = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, NULL, NULL);
  if (rd < 0) {
    fprintf(stderr, "dds_create_reader: %s\n", dds_strretcode(rd));
    return 1;
  }
  dds_sleepfor(DDS_SECS(atoi(argv[2])));
  void* buf[256] = {NULL};
  dds_sample_info_t info[256];
  const dds_return_t n = dds_read(rd, buf, info, 256, 256);
  for (dds_return_t i = 0; i < n; ++i) {
    if (!info[i].valid_data) continue;
    const dds_builtintopic_endpoint_t* e = buf[i];
    dds_reliability_kind_t rel = DDS_RELIABILITY_BEST_EFFORT;
    dds_duration_t blocking = 0;
    dds_durability_kind_t dur = DDS_DURABILITY_VOLATILE;
    dds_qget_reliability(e->qos, &rel, &blocking);
    dds_qget_durability(e->qos, &dur);
    printf("%s %s %s %s\n", e->topic_name, e->type_name, rel == DDS_RELIABILITY_RELIABLE ? "reliable" : "best_effort",
           dur == DDS_DURABILITY_TRANSIENT_LOCAL ? "transient_local" : dur == DDS_DURABILITY_VOLATILE ? "volatile" : "other");
  }
  if (n > 0) dds_return_loan(rd, buf, n);
  dds_delete(pp);
  return 0;
}
