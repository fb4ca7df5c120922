// The DDS RxO rules as check_compatibility applies them, and find_incompatible over a graph.
#include <gtest/gtest.h>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "roachlab/monitor/graph.hpp"

namespace {
using namespace roachlab::monitor;
constexpr std::int64_t kMs = 1'000'000;

std::vector<std::string> policies(const QosSummary& w, const QosSummary& r) {
  std::vector<std::string> out;
  for (const auto& x : check_compatibility(w, r))
    out.push_back(x.policy);
  return out;
}
using V = std::vector<std::string>;

TEST(QosCompat, DefaultsMatch) {
  EXPECT_TRUE(check_compatibility({}, {}).empty());
}

TEST(QosCompat, ReliabilityOfferedMustBeAtLeastRequested) {
  QosSummary be, rel;
  rel.reliability = Reliability::kReliable;
  EXPECT_EQ(policies(be, rel), V{"RELIABILITY"});
  EXPECT_TRUE(policies(rel, be).empty());
  EXPECT_TRUE(policies(rel, rel).empty());
  const auto why = check_compatibility(be, rel);
  EXPECT_EQ(why[0].detail, "writer BEST_EFFORT < reader RELIABLE");
}

TEST(QosCompat, DurabilityIsOrdered) {
  QosSummary vol, tl, tr, pe;
  tl.durability = Durability::kTransientLocal;
  tr.durability = Durability::kTransient;
  pe.durability = Durability::kPersistent;
  EXPECT_EQ(policies(vol, tl), V{"DURABILITY"});
  EXPECT_EQ(policies(tl, tr), V{"DURABILITY"});
  EXPECT_EQ(policies(tr, pe), V{"DURABILITY"});
  EXPECT_TRUE(policies(tl, vol).empty());
  EXPECT_TRUE(policies(pe, tl).empty());
}

TEST(QosCompat, DeadlineOfferedPeriodMustNotExceedRequested) {
  QosSummary w, r;
  w.deadline_ns = 120 * kMs;
  r.deadline_ns = 50 * kMs;
  EXPECT_EQ(policies(w, r), V{"DEADLINE"});
  EXPECT_TRUE(policies(r, w).empty());
  QosSummary none;  // infinite offered deadline vs a requested one
  EXPECT_EQ(policies(none, r), V{"DEADLINE"});
  EXPECT_TRUE(policies(w, none).empty());
  EXPECT_EQ(check_compatibility(w, r)[0].detail, "writer period 120 ms > reader period 50 ms");
}

TEST(QosCompat, LivelinessKindAndLease) {
  QosSummary aut, topic, part;
  topic.liveliness = Liveliness::kManualByTopic;
  part.liveliness = Liveliness::kManualByParticipant;
  EXPECT_EQ(policies(aut, topic), V{"LIVELINESS"});
  EXPECT_EQ(policies(part, topic), V{"LIVELINESS"});
  EXPECT_TRUE(policies(topic, aut).empty());
  EXPECT_TRUE(policies(topic, part).empty());
  QosSummary long_lease = topic, short_lease = topic;
  long_lease.lease_ns = 1000 * kMs;
  short_lease.lease_ns = 300 * kMs;
  EXPECT_EQ(policies(long_lease, short_lease), V{"LIVELINESS"});
  EXPECT_TRUE(policies(short_lease, long_lease).empty());
  // Both wrong: two reasons.
  QosSummary aut_long = aut;
  aut_long.lease_ns = 1000 * kMs;
  EXPECT_EQ(policies(aut_long, short_lease), (V{"LIVELINESS", "LIVELINESS"}));
}

TEST(QosCompat, OwnershipMustBeEqual) {
  QosSummary sh, ex;
  ex.ownership = Ownership::kExclusive;
  EXPECT_EQ(policies(sh, ex), V{"OWNERSHIP"});
  EXPECT_EQ(policies(ex, sh), V{"OWNERSHIP"});
  EXPECT_TRUE(policies(ex, ex).empty());
}

TEST(QosCompat, DestinationOrderAndPartitions) {
  QosSummary rx, src;
  src.destination_order = DestinationOrder::kBySource;
  EXPECT_EQ(policies(rx, src), V{"DESTINATION_ORDER"});
  EXPECT_TRUE(policies(src, rx).empty());
  QosSummary a, b, ab;
  a.partitions = {"lab"};
  b.partitions = {"sim"};
  ab.partitions = {"sim", "lab"};
  EXPECT_EQ(policies(a, b), V{"PARTITION"});
  EXPECT_TRUE(policies(a, ab).empty());
  EXPECT_EQ(policies(a, QosSummary{}), V{"PARTITION"});  // default partition is ""
}

TEST(QosCompat, SeveralViolationsAreAllReported) {
  QosSummary w, r;
  r.reliability = Reliability::kReliable;
  r.durability = Durability::kTransientLocal;
  r.deadline_ns = 10 * kMs;
  EXPECT_EQ(policies(w, r), (V{"RELIABILITY", "DURABILITY", "DEADLINE"}));
}

TEST(QosCompat, SummarizeReadsFastDdsQos) {
  namespace fdds = eprosima::fastdds::dds;
  fdds::DataWriterQos wq;
  wq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;  // Fast DDS writers default to TL
  wq.deadline().period = eprosima::fastrtps::Duration_t(0, 120'000'000);
  wq.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  wq.liveliness().lease_duration = eprosima::fastrtps::Duration_t(0, 300'000'000);
  const QosSummary w = summarize(wq);
  EXPECT_EQ(w.reliability, Reliability::kBestEffort);
  EXPECT_EQ(w.deadline_ns, 120 * kMs);
  EXPECT_EQ(w.liveliness, Liveliness::kManualByTopic);
  EXPECT_EQ(w.lease_ns, 300 * kMs);
  EXPECT_EQ(w.lifespan_ns, kInfinite);
  fdds::DataReaderQos rq;
  rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  rq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  const QosSummary r = summarize(rq);
  EXPECT_EQ(r.reliability, Reliability::kReliable);
  EXPECT_EQ(r.durability, Durability::kTransientLocal);
  EXPECT_EQ(r.deadline_ns, kInfinite);
  EXPECT_EQ(policies(w, r), (V{"RELIABILITY", "DURABILITY"}));
  EXPECT_EQ(describe(w),
            "BEST_EFFORT, VOLATILE, deadline 120 ms, liveliness MANUAL_BY_TOPIC 300 ms");
}

TEST(QosCompat, FindIncompatibleChecksEveryWriterReaderPairOfATopic) {
  EndpointInfo w1{true, "w1", "p1", "roach/rigid_body_pose", "roach::RigidBodyPose", {}, 0};
  EndpointInfo r_ok{false, "r1", "p2", "roach/rigid_body_pose", "roach::RigidBodyPose", {}, 0};
  EndpointInfo r_rel = r_ok;
  r_rel.guid = "r2";
  r_rel.qos.reliability = Reliability::kReliable;
  EndpointInfo r_type = r_ok;
  r_type.guid = "r3";
  r_type.type = "other::Pose";
  EndpointInfo r_other_topic = r_rel;
  r_other_topic.guid = "r4";
  r_other_topic.topic = "roach/motor_command";
  const auto bad = find_incompatible({w1, r_ok, r_rel, r_type, r_other_topic});
  ASSERT_EQ(bad.size(), 2u);
  EXPECT_EQ(bad[0].reader.guid, "r2");
  EXPECT_EQ(bad[0].reasons[0].policy, "RELIABILITY");
  EXPECT_EQ(bad[1].reader.guid, "r3");
  EXPECT_EQ(bad[1].reasons[0].policy, "TYPE");
}

TEST(DiscoveryGraph, RemovingAParticipantRemovesItsEndpoints) {
  DiscoveryGraph g;
  g.add_participant({"p1", "mocap@lab", "mocap", "lab", "42", true, 5});
  g.add_participant({"p2", "planner@lab", "planner", "lab", "43", true, 6});
  g.add_endpoint({true, "p1.w", "p1", "t", "T", {}, 7});
  g.add_endpoint({false, "p2.r", "p2", "t", "T", {}, 8});
  // A QoS change keeps the first discovery time.
  EndpointInfo changed{true, "p1.w", "p1", "t", "T", {}, 99};
  changed.qos.reliability = Reliability::kReliable;
  g.add_endpoint(changed);
  auto eps = g.endpoints();
  ASSERT_EQ(eps.size(), 2u);
  EXPECT_TRUE(eps[0].is_writer);
  EXPECT_EQ(eps[0].discovered_ns, 7);
  EXPECT_EQ(eps[0].qos.reliability, Reliability::kReliable);
  EXPECT_EQ(g.participant_of(eps[1]).name, "planner@lab");
  g.remove_participant("p1");
  eps = g.endpoints();
  ASSERT_EQ(eps.size(), 1u);
  EXPECT_EQ(eps[0].guid, "p2.r");
  EXPECT_EQ(g.participants().size(), 1u);
  g.remove_endpoint("p2.r");
  EXPECT_TRUE(g.endpoints().empty());
  EXPECT_EQ(g.participant_of({true, "x", "p9", "t", "T", {}, 0}).guid_prefix, "p9");
}

}  // namespace
