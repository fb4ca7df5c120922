// `roachlab record`: the live-topics recorder (or, with --from-bag, the same recorder run over an
// MCAP recording of those topics). It assembles the 24-value state at 10 Hz from the
// newest RigidBodyPose and RobotTelemetry with the planner's own conversion, input limits and
// state assembly (topic_inputs::RecorderStep), pairs it with the command being executed (the
// newest MotorCommand), and writes rollouts of --steps steps with the crash-safe DatasetWriter,
// so the same dataset comes from the real lab or the simulator (the planner's explore mode drives
// the robot meanwhile).
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>

#include "learning_verbs.hpp"
#include "roachlab/bag/mcap.hpp"
#include "roachlab/core/time.hpp"
#include "roachlab/data/dataset.hpp"
#include "roachlab/dds/participant.hpp"
#include "roachlab/planning/closed_loop.hpp"
#include "roachlab/runtime/cli_checks.hpp"
#include "roachlab/topic_inputs/topic_inputs.hpp"

namespace roachlab::cli {
namespace {

struct RecordOptions {
  std::string out;
  std::string terrain = "unknown";
  int rollouts = 0;  // 0: until stopped
  int steps = 50;
  int feature_dim = 0;
  int body_id = -1;
  int robot_id = 1;
  double rate_hz = 10.0;
  bool append = false;
  std::string from_bag;  // build the dataset from this MCAP recording instead of live topics
};

// The data set to record into: a new folder, or with --append an existing one (repaired first if
// a recorder left it mid-rollout) whose feature size and period match. Returns the first free
// rollout id.
data::DatasetWriter open_writer(const RecordOptions& o, const data::DatasetInfo& info,
                                std::int32_t* first_id) {
  *first_id = 0;
  if (!o.append) {
    const std::filesystem::path dir(o.out);
    if (std::filesystem::exists(dir / data::kMetaFileName) ||
        std::filesystem::exists(dir / data::kStepsFileName))
      throw std::invalid_argument("--out " + o.out +
                                  " already holds a data set: --append continues it, or choose "
                                  "another folder");
    return data::DatasetWriter::create(o.out, info);
  }
  auto writer = data::DatasetWriter::append(o.out);
  if (writer.info().feature_dim != info.feature_dim)
    throw std::invalid_argument("--append: " + o.out + " holds features of size " +
                                std::to_string(writer.info().feature_dim) + ", not " +
                                std::to_string(info.feature_dim) + " (--feature-dim)");
  if (std::abs(writer.info().control_period - info.control_period) > 1e-9)
    throw std::invalid_argument("--append: " + o.out + " was recorded at another --rate");
  for (const auto& r : data::rollout_ranges(data::load_dataset(o.out)))
    *first_id = std::max(*first_id, r.id + 1);
  return writer;
}

// The newest sample of each input, as a tick sees them.
struct Inputs {
  std::optional<roach::RigidBodyPose> pose;
  std::optional<roach::RobotTelemetry> tele;
  std::optional<roach::TerrainFeatures> features;
  std::optional<roach::MotorCommand> command;
  int body = -1;
  int robot = 1;
  // The filters of the live readers: one rigid body (the first seen unless --body-id), one robot.
  void take(const roach::RigidBodyPose& p) {
    if (body < 0)
      body = p.body_id();
    if (p.body_id() == body)
      pose = p;
  }
  void take(const roach::RobotTelemetry& t) {
    if (t.robot_id() == robot)
      tele = t;
  }
  void take(const roach::TerrainFeatures& f) {
    if (f.source_id() == robot)
      features = f;
  }
  void take(const roach::MotorCommand& c) {
    if (c.robot_id() == robot)
      command = c;
  }
};

// One tick of the recorder (live: on the wall clock; --from-bag: on the recording's clock) and
// the rollouts it opens and closes: the same rules either way.
class Rollouts {
 public:
  Rollouts(data::DatasetWriter& writer, const RecordOptions& o, int terrain, std::int32_t first_id)
      : writer_(writer),
        o_(o),
        terrain_(terrain),
        first_id_(first_id),
        recorder_(planning::InputLimits{}, o.feature_dim) {}

  void tick(const Inputs& in, std::int64_t now) {
    const topic_inputs::RecorderTick t =
        recorder_.update(in.pose, in.tele, in.features, in.command, now);
    if (t.action == topic_inputs::RecordAction::kSkip) {
      ++skipped_;
      close("inputs missing or stale");
      return;
    }
    if (t.action == topic_inputs::RecordAction::kSeed)
      return;  // the first sample after a gap only seeds the finite differences
    // The command being executed now acts during (t, t + 1]; a stale or stopping one is zero.
    if (!open_) {
      writer_.begin_rollout(first_id_ + rollout_);
      open_ = true;
    }
    writer_.add_step(ns_to_s(now), step_, terrain_, t.state, t.command,
                     o_.feature_dim > 0 ? in.features->features().data() : nullptr);
    if (++step_ >= o_.steps)
      close("complete");
  }

  void close(const char* why) {
    if (!open_)
      return;
    if (step_ >= 2) {
      writer_.end_rollout();
      std::printf("rollout %d: %d steps (%s)\n", first_id_ + rollout_, step_, why);
      std::fflush(stdout);
      ++rollout_;
    } else {
      writer_.abort_rollout();
    }
    open_ = false;
    step_ = 0;
  }

  bool done() const { return o_.rollouts > 0 && rollout_ >= o_.rollouts; }
  int rollouts() const { return rollout_; }
  int skipped() const { return skipped_; }

 private:
  data::DatasetWriter& writer_;
  const RecordOptions& o_;
  int terrain_;
  std::int32_t first_id_;
  topic_inputs::RecorderStep recorder_;
  int rollout_ = 0, step_ = 0, skipped_ = 0;
  bool open_ = false;
};

// Decodes a recorded message into `sample` (false: not this type's bytes).
template <class T>
bool decode(const bag::MessageView& m, T& sample) {
  typename dds::PubSubTypeOf<T>::type type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(m.size));
  std::copy(m.data, m.data + m.size, payload.data);
  payload.length = static_cast<std::uint32_t>(m.size);
  try {
    return type.deserialize(&payload, &sample);
  } catch (const std::exception&) {
    return false;
  }
}

// --from-bag: the recording's messages in their order, ticks on the grid of periods of its log
// clock (the host clock it was recorded on), each tick seeing what had arrived before it, as the
// live recorder does.
void replay_bag(const std::string& file, Inputs& in, Rollouts& rollouts, std::int64_t period_ns,
                std::uint64_t* undecodable) {
  std::int64_t next_tick = -1;
  bag::read_mcap(file, [&](const bag::MessageView& m) {
    const auto t = static_cast<std::int64_t>(m.header.log_time_ns);
    if (next_tick < 0)
      next_tick = (t / period_ns + 1) * period_ns;
    while (t >= next_tick && !rollouts.done()) {
      rollouts.tick(in, next_tick);
      next_tick += period_ns;
    }
    if (rollouts.done())
      return false;
    const std::string& topic = m.channel->topic;
    bool ok = true;
    if (topic == dds::topics::kRigidBodyPose.name) {
      roach::RigidBodyPose p;
      if ((ok = decode(m, p)))
        in.take(p);
    } else if (topic == dds::topics::kRobotTelemetry.name) {
      roach::RobotTelemetry r;
      if ((ok = decode(m, r)))
        in.take(r);
    } else if (topic == dds::topics::kTerrainFeatures.name) {
      roach::TerrainFeatures f;
      if ((ok = decode(m, f)))
        in.take(f);
    } else if (topic == dds::topics::kMotorCommand.name) {
      roach::MotorCommand c;
      if ((ok = decode(m, c)))
        in.take(c);
    }
    if (!ok)
      ++*undecodable;
    return true;
  });
}

int record(runtime::ServiceApp& app, const RecordOptions& o) {
  data::DatasetInfo info;
  info.feature_dim = o.feature_dim;
  info.control_period = 1.0 / o.rate_hz;
  int terrain = -1;
  for (std::size_t i = 0; i < info.terrain_names.size(); ++i) {
    if (info.terrain_names[i] == o.terrain)
      terrain = static_cast<int>(i);
  }
  if (terrain < 0 && o.terrain != "unknown") {
    throw std::invalid_argument("--terrain '" + o.terrain + "' is not one of the data set's names");
  }
  if (!o.from_bag.empty())
    bag::read_mcap(o.from_bag);  // not an MCAP file: the error before a dataset is created
  std::int32_t first_id = 0;
  auto writer = open_writer(o, info, &first_id);
  Rollouts rollouts(writer, o, terrain, first_id);
  Inputs in;
  in.body = o.body_id;
  in.robot = o.robot_id;
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / o.rate_hz));

  if (!o.from_bag.empty()) {
    std::uint64_t undecodable = 0;
    replay_bag(o.from_bag, in, rollouts,
               std::chrono::duration_cast<std::chrono::nanoseconds>(period).count(), &undecodable);
    rollouts.close("end of the recording");
    std::printf("%d rollouts, %llu rows from %s -> %s (%d ticks skipped for missing inputs",
                rollouts.rollouts(), static_cast<unsigned long long>(writer.committed_rows()),
                o.from_bag.c_str(), o.out.c_str(), rollouts.skipped());
    if (undecodable > 0)
      std::printf(", %llu messages undecodable", static_cast<unsigned long long>(undecodable));
    std::printf(")\n");
    return 0;
  }

  std::mutex m;
  dds::Participant participant(app.participant_config());
  auto on = [&](const auto& sample, const dds::SampleMeta&) {
    std::lock_guard<std::mutex> lock(m);
    in.take(sample);
  };
  auto r1 = participant.create_reader(dds::topics::kRigidBodyPose, on);
  auto r2 = participant.create_reader(dds::topics::kRobotTelemetry, on);
  auto r3 = participant.create_reader(dds::topics::kTerrainFeatures, on);
  auto r4 = participant.create_reader(dds::topics::kMotorCommand, on);

  // Ticks on the host clock's grid of periods (10 Hz: every 100 ms since the epoch), as
  // --from-bag ticks on the recording's clock: live and from a recording of it, the ticks fall at
  // the same instants and see the same samples (but those within the wake-up latency, ~0.1 ms).
  const std::int64_t period_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(period).count();
  std::int64_t grid = (wall_now_ns() / period_ns + 1) * period_ns;
  while (!app.stop_requested() && !rollouts.done()) {
    if (!app.sleep_for(std::chrono::nanoseconds(std::max<std::int64_t>(0, grid - wall_now_ns()))))
      break;
    Inputs now_in;
    {
      std::lock_guard<std::mutex> lock(m);
      now_in = in;
    }
    rollouts.tick(now_in, wall_now_ns());
    grid += period_ns;
    if (grid <= wall_now_ns())  // a tick overran a period: on to the next grid point
      grid = (wall_now_ns() / period_ns + 1) * period_ns;
  }
  rollouts.close("stopped");
  std::printf("%d rollouts, %llu rows -> %s (%d ticks skipped for missing inputs)\n",
              rollouts.rollouts(), static_cast<unsigned long long>(writer.committed_rows()),
              o.out.c_str(), rollouts.skipped());
  return 0;
}

}  // namespace

void add_record_verb(CLI::App& app, runtime::ServiceApp& service, std::vector<Verb>& verbs) {
  auto o = std::make_shared<RecordOptions>();
  auto* cmd = app.add_subcommand(
      "record", "Record live topics (pose, telemetry, features, commands) into a dataset");
  cmd->add_option("--out", o->out, "Dataset folder to create (or continue, with --append)")
      ->required();
  cmd->add_flag("--append", o->append,
                "Continue an existing dataset folder (one a crash or a full disk left is repaired "
                "first: `roachlab dataset recover`)");
  cmd->add_option("--terrain", o->terrain, "Terrain label of the rows (or unknown)")
      ->capture_default_str();
  cmd->add_option("--rollouts", o->rollouts, "Rollouts to record (0: until stopped)")
      ->capture_default_str();
  cmd->add_option("--steps", o->steps, "Steps per rollout")
      ->check(roachlab::cli_checks::Range(2, 100000))
      ->capture_default_str();
  cmd->add_option("--feature-dim", o->feature_dim, "Record TerrainFeatures of this size (0: none)")
      ->check(roachlab::cli_checks::Range(0, 64))
      ->capture_default_str();
  cmd->add_option("--body-id", o->body_id, "Mocap rigid body (-1: the first seen)")
      ->capture_default_str();
  cmd->add_option("--robot-id", o->robot_id, "Robot radio address")->capture_default_str();
  cmd->add_option("--from-bag", o->from_bag,
                  "Build the dataset from an MCAP recording (roachlab bag record) instead of the "
                  "live topics: ticks on the same grid of periods, on the recording's clock")
      ->check(CLI::ExistingFile);
  verbs.push_back({cmd, [o, &service] { return record(service, *o); }});
}

}  // namespace roachlab::cli
