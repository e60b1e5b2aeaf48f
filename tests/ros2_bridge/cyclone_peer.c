/* A ROS 2 peer of ANOTHER DDS vendor, Cyclone DDS (Debian cyclonedds-dev), for
 * tests/ros2_bridge/cyclone_peer_test.cpp. Its types come from Cyclone's idlc on the same
 * IDL Gust builds with fastddsgen (components/ros2_bridge/idl/ros2_standard_msgs.idl, and
 * the wire form of ros2/gust_msgs), so what matches here is the wire itself.
 *
 *   gust_test_cyclone_peer DOMAIN TIMEOUT_S
 *
 * Every 50 ms it publishes, as a VIO and a depth camera driver would:
 *   rt/vio/odometry               nav_msgs/Odometry: frame map, child base_link, position
 *                                 (1.5, -2.25, 3.0), yaw +90 deg, stamp kSec.kNanosec + k * 50 ms
 *   rt/camera/depth/color/points  sensor_msgs/PointCloud2 (frame camera_depth_optical_frame,
 *                                 the same stamp): x y z float32 + rgb, point_step 16, two
 *                                 points (0, 0, 2) and (1, 0, 2)
 * and reads (reliable, transient local)
 *   rt/gust/reference_path        nav_msgs/Path from gust_ros2_bridge
 *   rt/uav1/reference_path        gust_msgs/ReferencePath from a Gust process on --wire ros2
 * printing one line per message received ("path ...", "gust_path ..."). It exits 0 once it
 * has both and has published 40 more cycles (2 s for Gust to check its side), 1 on timeout. */
#include <dds/dds.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gust_msgs_wire.h"
#include "ros2_standard_msgs.h"

static const int32_t kSec = 1766050000;
static const uint32_t kNanosec = 123456789u;

static void set_stamp(builtin_interfaces_msg_dds__Time_* t, int k) {
  const uint64_t ns = (uint64_t)kNanosec + (uint64_t)k * 50000000u;
  t->sec = kSec + (int32_t)(ns / 1000000000u);
  t->nanosec = (uint32_t)(ns % 1000000000u);
}

static dds_entity_t topic(dds_entity_t pp, const dds_topic_descriptor_t* d, const char* name) {
  const dds_entity_t t = dds_create_topic(pp, d, name, NULL, NULL);
  if (t < 0) {
    fprintf(stderr, "cyclone_peer: topic %s: %s\n", name, dds_strretcode(-t));
    exit(1);
  }
  return t;
}

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: gust_test_cyclone_peer DOMAIN TIMEOUT_S\n");
    return 2;
  }
  const dds_entity_t pp = dds_create_participant((dds_domainid_t)atoi(argv[1]), NULL, NULL);
  if (pp < 0) {
    fprintf(stderr, "cyclone_peer: participant: %s\n", dds_strretcode(-pp));
    return 1;
  }
  const double timeout_s = atof(argv[2]);
  const dds_entity_t odom_w = dds_create_writer(pp, topic(pp, &nav_msgs_msg_dds__Odometry__desc, "rt/vio/odometry"), NULL, NULL);
  const dds_entity_t cloud_w = dds_create_writer(
      pp, topic(pp, &sensor_msgs_msg_dds__PointCloud2__desc, "rt/camera/depth/color/points"), NULL, NULL);
  dds_qos_t* latched = dds_create_qos();
  dds_qset_reliability(latched, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(latched, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(latched, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t path_r =
      dds_create_reader(pp, topic(pp, &nav_msgs_msg_dds__Path__desc, "rt/gust/reference_path"), latched, NULL);
  const dds_entity_t gust_path_r = dds_create_reader(
      pp, topic(pp, &gust_msgs_msg_dds__ReferencePath__desc, "rt/uav1/reference_path"), latched, NULL);
  dds_delete_qos(latched);
  if (odom_w < 0 || cloud_w < 0 || path_r < 0 || gust_path_r < 0) {
    fprintf(stderr, "cyclone_peer: cannot create its writers and readers\n");
    return 1;
  }

  nav_msgs_msg_dds__Odometry_ odom;
  memset(&odom, 0, sizeof odom);
  odom.header.frame_id = "map";
  odom.child_frame_id = "base_link";
  odom.pose.pose.position.x = 1.5;
  odom.pose.pose.position.y = -2.25;
  odom.pose.pose.position.z = 3.0;
  odom.pose.pose.orientation.z = 0.70710678118654752;  /* yaw +90 deg */
  odom.pose.pose.orientation.w = 0.70710678118654752;

  static const char* names[4] = {"x", "y", "z", "rgb"};
  sensor_msgs_msg_dds__PointField_ fields[4];
  for (uint32_t i = 0; i < 4; ++i) {
    fields[i].name = (char*)names[i];
    fields[i].offset = 4 * i;
    fields[i].datatype = 7; /* FLOAT32 */
    fields[i].count = 1;
  }
  const float xyz[2][4] = {{0.0f, 0.0f, 2.0f, 0.0f}, {1.0f, 0.0f, 2.0f, 0.0f}};
  uint8_t data[32];
  memcpy(data, xyz, sizeof data); /* little endian (x86) */
  sensor_msgs_msg_dds__PointCloud2_ cloud;
  memset(&cloud, 0, sizeof cloud);
  cloud.header.frame_id = "camera_depth_optical_frame";
  cloud.height = 1;
  cloud.width = 2;
  cloud.fields._buffer = fields;
  cloud.fields._length = cloud.fields._maximum = 4;
  cloud.is_bigendian = false;
  cloud.point_step = 16;
  cloud.row_step = 32;
  cloud.data._buffer = data;
  cloud.data._length = cloud.data._maximum = sizeof data;
  cloud.is_dense = true;

  int have_path = 0, have_gust_path = 0, after = 0;
  void* samples[1] = {NULL};
  dds_sample_info_t info;
  for (int k = 0; k * 0.05 < timeout_s; ++k) {
    set_stamp(&odom.header.stamp, k);
    set_stamp(&cloud.header.stamp, k);
    dds_write(odom_w, &odom);
    dds_write(cloud_w, &cloud);

    samples[0] = NULL;
    while (dds_take(path_r, samples, &info, 1, 1) > 0) {
      const nav_msgs_msg_dds__Path_* p = samples[0];
      if (info.valid_data && p->poses._length > 0) {
        const geometry_msgs_msg_dds__PoseStamped_* first = &p->poses._buffer[0];
        const geometry_msgs_msg_dds__PoseStamped_* last = &p->poses._buffer[p->poses._length - 1];
        printf("path frame=%s stamp=%d.%09u poses=%u first=(%.17g %.17g %.17g) first_stamp=%d.%09u "
               "last=(%.17g %.17g %.17g) last_q=(%.17g %.17g %.17g %.17g)\n",
               p->header.frame_id, p->header.stamp.sec, p->header.stamp.nanosec, p->poses._length,
               first->pose.position.x, first->pose.position.y, first->pose.position.z, first->header.stamp.sec,
               first->header.stamp.nanosec, last->pose.position.x, last->pose.position.y, last->pose.position.z,
               last->pose.orientation.x, last->pose.orientation.y, last->pose.orientation.z, last->pose.orientation.w);
        have_path = 1;
      }
      dds_return_loan(path_r, samples, 1);
      samples[0] = NULL;
    }
    while (dds_take(gust_path_r, samples, &info, 1, 1) > 0) {
      const gust_msgs_msg_dds__ReferencePath_* p = samples[0];
      if (info.valid_data && p->samples._length > 0) {
        const gust_msgs_msg_dds__PathSample_* s = &p->samples._buffer[p->samples._length - 1];
        printf("gust_path path_id=%u goal_id=%u reaches_goal=%d dt=%.17g samples=%u frame=%s stamp_ns=%lld "
               "last=(%.17g %.17g %.17g) last_t_ns=%lld last_yaw=%.17g nominal_force=(%.17g %.17g %.17g)\n",
               p->path_id, p->goal_id, (int)p->reaches_goal, p->dt, p->samples._length, p->header.frame_id,
               (long long)p->header.stamp_ns, s->position.x, s->position.y, s->position.z, (long long)s->t_ns, s->yaw,
               p->nominal_force.x, p->nominal_force.y, p->nominal_force.z);
        have_gust_path = 1;
      }
      dds_return_loan(gust_path_r, samples, 1);
      samples[0] = NULL;
    }
    fflush(stdout);
    if (have_path && have_gust_path && ++after >= 40) {
      dds_delete(pp);
      return 0;
    }
    dds_sleepfor(DDS_MSECS(50));
  }
  fprintf(stderr, "cyclone_peer: timed out after %.1f s (nav_msgs/Path %s, gust_msgs/ReferencePath %s)\n", timeout_s,
          have_path ? "received" : "missing", have_gust_path ? "received" : "missing");
  dds_delete(pp);
  return 1;
}
