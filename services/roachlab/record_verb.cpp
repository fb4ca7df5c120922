// `roachlab record`: the live-topics recorder. It assembles the 24-value state at 10 Hz from the
// newest RigidBodyPose and RobotTelemetry with the planner's own conversion, input limits and
// state assembly (topic_inputs::RecorderStep), pairs it with the command being executed (the
// newest MotorCommand), and writes rollouts of --steps steps with the crash-safe DatasetWriter,
// so the same dataset comes from the real lab or the simulator (the planner's explore mode drives
// the robot meanwhile).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>

#include "learning_verbs.hpp"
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
  std::int32_t first_id = 0;
  auto writer = open_writer(o, info, &first_id);

  std::mutex m;
  std::optional<roach::RigidBodyPose> pose;
  std::optional<roach::RobotTelemetry> tele;
  std::optional<roach::TerrainFeatures> features;
  std::optional<roach::MotorCommand> command;
  int body = o.body_id;
  dds::Participant participant(app.participant_config());
  auto r1 = participant.create_reader(dds::topics::kRigidBodyPose,
                                      [&](const roach::RigidBodyPose& p, const dds::SampleMeta&) {
                                        std::lock_guard<std::mutex> lock(m);
                                        if (body < 0)
                                          body = p.body_id();
                                        if (p.body_id() == body)
                                          pose = p;
                                      });
  auto r2 = participant.create_reader(dds::topics::kRobotTelemetry,
                                      [&](const roach::RobotTelemetry& t, const dds::SampleMeta&) {
                                        std::lock_guard<std::mutex> lock(m);
                                        if (t.robot_id() == o.robot_id)
                                          tele = t;
                                      });
  auto r3 = participant.create_reader(dds::topics::kTerrainFeatures,
                                      [&](const roach::TerrainFeatures& f, const dds::SampleMeta&) {
                                        std::lock_guard<std::mutex> lock(m);
                                        if (f.source_id() == o.robot_id)
                                          features = f;
                                      });
  auto r4 = participant.create_reader(dds::topics::kMotorCommand,
                                      [&](const roach::MotorCommand& c, const dds::SampleMeta&) {
                                        std::lock_guard<std::mutex> lock(m);
                                        if (c.robot_id() == o.robot_id)
                                          command = c;
                                      });

  // The planner's staleness limits (planning::InputLimits defaults, as PlannerSettings::inputs).
  topic_inputs::RecorderStep recorder(planning::InputLimits{}, o.feature_dim);
  int rollout = 0, step = 0, skipped = 0;
  bool open = false;
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / o.rate_hz));
  auto next = std::chrono::steady_clock::now();
  auto close = [&](const char* why) {
    if (!open)
      return;
    if (step >= 2) {
      writer.end_rollout();
      std::printf("rollout %d: %d steps (%s)\n", first_id + rollout, step, why);
      std::fflush(stdout);
      ++rollout;
    } else {
      writer.abort_rollout();
    }
    open = false;
    step = 0;
  };
  while (!app.stop_requested() && (o.rollouts == 0 || rollout < o.rollouts)) {
    next += period;
    if (!app.sleep_until(next))
      break;
    decltype(pose) p;
    decltype(tele) t;
    decltype(features) f;
    decltype(command) c;
    {
      std::lock_guard<std::mutex> lock(m);
      p = pose;
      t = tele;
      f = features;
      c = command;
    }
    const std::int64_t now = wall_now_ns();
    const topic_inputs::RecorderTick tick = recorder.update(p, t, f, c, now);
    if (tick.action == topic_inputs::RecordAction::kSkip) {
      ++skipped;
      close("inputs missing or stale");
      continue;
    }
    if (tick.action == topic_inputs::RecordAction::kSeed)
      continue;  // the first sample after a gap only seeds the finite differences
    // The command being executed now acts during (t, t + 1]; a stale or stopping one is zero.
    if (!open) {
      writer.begin_rollout(first_id + rollout);
      open = true;
    }
    writer.add_step(ns_to_s(now), step, terrain, tick.state, tick.command,
                    o.feature_dim > 0 ? f->features().data() : nullptr);
    if (++step >= o.steps)
      close("complete");
  }
  close("stopped");
  std::printf("%d rollouts, %llu rows -> %s (%d ticks skipped for missing inputs)\n", rollout,
              static_cast<unsigned long long>(writer.committed_rows()), o.out.c_str(), skipped);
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
  verbs.push_back({cmd, [o, &service] { return record(service, *o); }});
}

}  // namespace roachlab::cli
