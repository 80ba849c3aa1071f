/* SPDX-License-Identifier: MIT
 * An intruder for the security test: publishes fake poses of robot ROBOT on
 * rt/perimeter/robot_<ROBOT>/pose (geometry_msgs/PoseStamped, the QoS our
 * readers ask for) every 20 ms for SECONDS, at (X, 0, -1) with a stamp of
 * 10^6 s (newer than any real pose: an agent that accepts one keeps it).
 * With SECDIR IDENTITY it joins with those DDS Security credentials
 * (SECDIR/IDENTITY/{cert,key,permissions.p7s}, SECDIR/{identity_ca,permissions_ca}.pem,
 * SECDIR/governance.p7s), e.g. another CA's. No project code beyond the IDL.
 * Prints "matched N": the most readers its writer ever matched. SIGTERM or
 * SIGINT end it early (still printing).
 * usage: dds_inject DOMAIN SECONDS ROBOT X [SECDIR IDENTITY] */
#include <dds/dds.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geometry_msgs.h"

static volatile sig_atomic_t stop = 0;
static void on_signal(int sig) {
  (void)sig;
  stop = 1;
}

static void prop(dds_qos_t* q, const char* name, const char* dir, const char* file) {
  char v[4096];
  snprintf(v, sizeof v, "file:%s/%s", dir, file);
  dds_qset_prop(q, name, v);
}

int main(int argc, char** argv) {
  if (argc != 5 && argc != 7) {
    fprintf(stderr, "usage: dds_inject DOMAIN SECONDS ROBOT X [SECDIR IDENTITY]\n");
    return 2;
  }
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  dds_qos_t* pq = NULL;
  if (argc == 7) {
    char f[1024];
    pq = dds_create_qos();
    dds_qset_prop(pq, "dds.sec.auth.library.path", "dds_security_auth");
    dds_qset_prop(pq, "dds.sec.auth.library.init", "init_authentication");
    dds_qset_prop(pq, "dds.sec.auth.library.finalize", "finalize_authentication");
    dds_qset_prop(pq, "dds.sec.crypto.library.path", "dds_security_crypto");
    dds_qset_prop(pq, "dds.sec.crypto.library.init", "init_crypto");
    dds_qset_prop(pq, "dds.sec.crypto.library.finalize", "finalize_crypto");
    dds_qset_prop(pq, "dds.sec.access.library.path", "dds_security_ac");
    dds_qset_prop(pq, "dds.sec.access.library.init", "init_access_control");
    dds_qset_prop(pq, "dds.sec.access.library.finalize", "finalize_access_control");
    prop(pq, "dds.sec.auth.identity_ca", argv[5], "identity_ca.pem");
    snprintf(f, sizeof f, "%s/cert.pem", argv[6]);
    prop(pq, "dds.sec.auth.identity_certificate", argv[5], f);
    snprintf(f, sizeof f, "%s/key.pem", argv[6]);
    prop(pq, "dds.sec.auth.private_key", argv[5], f);
    prop(pq, "dds.sec.access.permissions_ca", argv[5], "permissions_ca.pem");
    prop(pq, "dds.sec.access.governance", argv[5], "governance.p7s");
    snprintf(f, sizeof f, "%s/permissions.p7s", argv[6]);
    prop(pq, "dds.sec.access.permissions", argv[5], f);
  }
  const dds_entity_t pp = dds_create_participant((dds_domainid_t)atoi(argv[1]), pq, NULL);
  if (pq) dds_delete_qos(pq);
  if (pp < 0) {
    fprintf(stderr, "dds_inject: dds_create_participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  char name[64];
  snprintf(name, sizeof name, "rt/perimeter/robot_%d/pose", atoi(argv[3]));
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_deadline(q, DDS_MSECS(100));
  const dds_entity_t tp = dds_create_topic(pp, &geometry_msgs_msg_dds__PoseStamped__desc, name, q, NULL);
  const dds_entity_t wr = tp < 0 ? tp : dds_create_writer(pp, tp, q, NULL);
  dds_delete_qos(q);
  if (wr < 0) {
    fprintf(stderr, "dds_inject: create writer on %s: %s\n", name, dds_strretcode(wr));
    dds_delete(pp);
    return 1;
  }
  geometry_msgs_msg_dds__PoseStamped_ s;
  memset(&s, 0, sizeof s);
  s.header.stamp.sec = 1000000;
  s.header.frame_id = "world";
  s.pose.position.x = atof(argv[4]);
  s.pose.position.z = -1.0;
  s.pose.orientation.w = 1.0;
  const int n = (int)(atof(argv[2]) / 0.02);
  uint32_t matched = 0;
  for (int i = 0; i < n && !stop; ++i) {
    dds_publication_matched_status_t st;
    if (dds_get_publication_matched_status(wr, &st) == DDS_RETCODE_OK && st.current_count > matched) {
      matched = st.current_count;
    }
    dds_write(wr, &s);
    dds_sleepfor(DDS_MSECS(20));
  }
  printf("matched %u\n", matched);
  dds_delete(pp);
  return 0;
}
