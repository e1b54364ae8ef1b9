#pragma once
// AntMazeEnv: the HIRO/HRAC ant (written for this project) in a maze built from a MazeSpec, plus
// the extra bodies of the manipulation tasks (movable blocks, a raised floor with a chasm),
// simulated with MuJoCo 2.2. Goal-conditioned in the Gymnasium goal-env convention.
//
// The robot: the HIRO ant, written anew from its facts. The papers do not give them; they were
// read in DHRL's copy of the HIRO asset (jayLEE0301/dhrl_official envs/antenv/assets/ant.xml) and
// HRAC's envs/ant.py (frame skip 5), maze_env.py (maze height, blocks):
//   torso: sphere r 0.25 at z 0.75 (+ the platform height in a raised maze), free joint "root";
//   legs 1..4 towards (+x,+y), (-x,+y), (-x,-y), (+x,-y), each three capsules r 0.08 (density
//   5) spanning (0.2, 0.2), (0.2, 0.2) and (0.4, 0.4) along the leg's diagonal; hip_k hinges
//   about z in [-30, 30] deg between the first two, ankle_k about the horizontal axis across the
//   leg in [30, 70] deg (legs 1, 4) or [-70, -30] deg (legs 2, 3); armature 1, damping 1.
//   contacts: condim 3, friction (1, 0.5, 0.5), solref (0.02, 1), solimp (0.8, 0.8, 0.01), margin
//   0.01; solimp (0.995, 0.995, 0.01) in mazes with movable blocks (HRAC's maze_env.py does so
//   "to perform better contact detection"). The ant never collides with itself.
//   actuators: 8 motors, ctrl range [-1, 1], gear 30, so the torque range is HIRO's [-30, 30]
//   (HIRO writes ctrlrange -30..30 with gear 1), in HIRO's order:
//     action = [hip_4, ankle_4, hip_1, ankle_1, hip_2, ankle_2, hip_3, ankle_3].
//   integration: RK4, timestep 0.02 s, frame skip 5 (HRAC envs/ant.py), so one env step = 0.1 s.
//   Under uniform random actions it walks 2-4 m per 1000-step episode and never flips or goes
//   non-finite (tests/envs/ant_maze_test.cpp steps it 2000 times).
//
// Observation (30-d, as HRAC's maze_env: ant qpos[:15], qvel[:14], time):
//   [0..2]   torso x, y, z (world)           [3..6]   torso quaternion w, x, y, z
//   [7..14]  joint angles hip_1, ankle_1, hip_2, ankle_2, hip_3, ankle_3, hip_4, ankle_4 (rad)
//   [15..17] torso linear velocity (world)   [18..20] torso angular velocity (torso frame)
//   [21..28] joint velocities, same order as [7..14]
//   [29]     0.001 * (steps taken in the episode)
// Block joints come after the ant's in qpos/qvel and are not observed (as in HRAC).
// achieved_goal = torso (x, y), or (x, y, z) when the protocol's goal_dim is 3 (AntFall).
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/goal_env.h"
#include "core/maze_spec.h"
#include "core/rng.h"
#include "envs/mujoco_env.h"

struct mjModel_;
struct mjData_;

namespace dgrl {

// A movable block filling one maze cell (HRAC's Move.XY / Move.YZ cells). A MazeSpec grid has no
// symbol for it, so the cell is '.' in the maze file and the block is listed here.
struct AntBlock {
  std::array<int, 2> cell{{0, 0}};  // [row, col]; must be a free cell
  bool move_x = false, move_y = false, move_z = false;
  // A block that moves along z (HRAC's YZ block) rests on the raised floor and drops into a chasm:
  // its x/y travel is limited to +-cell_size and its z travel to [-platform_height, 0.1]
  // (HRAC: [-platform_height, 0]). Other blocks slide without limits. Size, mass and damping: see
  // AntMazeEnv::kBlock*.
};
// Everything besides the grid that shapes the world: HRAC's maze structure has symbols (movable
// blocks 'M', chasm -1) that MazeSpec cannot express.
struct AntMazeExtras {
  std::vector<AntBlock> blocks;
  // Free cells without floor under them. Needs platform_height > 0.
  std::vector<std::array<int, 2>> chasm_cells;
  // > 0 raises every non-chasm cell (walls included) on a box of this height and lifts the walls,
  // the blocks and the ant's start by it (HRAC: 0.5 * cell size whenever the maze has a chasm).
  double platform_height = 0.0;
};

// One evaluation task: torso (x, y) uniform in `start`, goal uniform in [goal_low, goal_high]
// (equal bounds: a fixed goal). A start box may be a single point.
struct AntTask {
  Rect start;
  Vec goal_low, goal_high;  // goal_dim values each
};

enum class AntStart {
  kEvalStart,  // the start box of a uniformly drawn eval task (HRAC)
  kFree,       // uniform over free space with start_clearance (RIS)
};

enum class AntGoal {
  kEvalGoal,  // the goal box of the same drawn eval task (HRAC's fixed-goal tasks)
  kBox,       // uniform in train_goal_box, walls included (HRAC AntMaze: [-4, 20]^2)
  kFree,      // uniform over train_goal_box (all-zero: the maze bounds) minus walls inflated
              // by goal_clearance (RIS, DHRL)
  // kBox and kFree draw (x, y) goals only, so they need goal_dim 2.
};

enum class EvalOrder {
  kCycle,   // the i-th eval reset since the last seeded reset uses task i mod n
  kRandom,  // each eval reset draws a task uniformly from the env's stream
};

// The protocol: everything besides the world that defines a task and its reported numbers.
struct AntMazeProtocol {
  std::string name;                 // registry name, becomes EnvSpec::name
  std::string variant;              // named protocol, e.g. "hrac"; printed in every protocol string
  std::string source;               // where the numbers come from, printed too
  int goal_dim = 2;                 // 2: torso xy; 3: torso xyz (AntFall)
  double success_threshold = 0.5;   // success iff ||achieved - desired|| <= threshold
  int max_episode_steps = 500;      // truncated at this step
  bool sparse_reward = true;        // sparse: 0 / -1; dense: -distance
  std::vector<AntTask> eval_tasks;  // non-empty; starts free for the torso, goals reachable
  EvalOrder eval_order = EvalOrder::kCycle;
  AntStart train_start = AntStart::kEvalStart;
  AntGoal train_goal = AntGoal::kEvalGoal;
  Rect train_goal_box;            // for kBox / kFree; all-zero means the maze bounds (kFree)
  double start_clearance = 0.75;  // kFree starts keep this far from walls (RIS's ant radius)
  double goal_clearance = 0.75;   // kFree goals keep this far from walls
  bool train_random_yaw = false;  // training starts turn the torso by a uniform yaw (RIS)
  // HRAC's reset_model noise on every ant qpos (U(-n, n)) and qvel (n * N(0, 1)); the torso's
  // x, y come from the start box instead.
  double joint_noise = 0.1;
  std::string note;  // caveats printed at the end of the protocol string
};

class AntMazeEnv : public GoalEnv, public MujocoEnv {
 public:
  // Physics constants of the HIRO ant (see the header comment).
  static constexpr double kTimestep = 0.02;  // MuJoCo step (s), RK4 integrator
  static constexpr int kFrameSkip = 5;       // MuJoCo steps per env step: 0.1 s per step
  static constexpr double kGear = 30.0;      // motor torque at |ctrl| = 1 (N m)
  static constexpr double kTorsoRadius = 0.25;
  static constexpr double kTorsoHeight = 0.75;  // initial torso z above the floor it stands on
  static constexpr int kAntQpos = 15, kAntQvel = 14, kActDim = 8, kObsDim = 30;
  static constexpr double kTimeScale = 0.001;  // observation[29] = kTimeScale * step
  // Blocks: HRAC gives them 0.2 g (XY) and 1 g (YZ). MuJoCo scales its soft constraints by the
  // effective mass, so blocks that light are soft. Measured here: the ant standing on the sunk
  // 1 g block pressed it 1.2 m below its joint limit; a 20 N push on the ant drove a 0.2 g block
  // 0.8 m into a wall (0.2 m at rest). At 0.1 kg: 2 mm and 1 cm, and the ant (0.91 kg) still
  // pushes the block easily (about 1 N of friction on the platform).
  static constexpr double kBlockMass = 0.1;
  // HRAC shrinks only its falling block to 0.99 of the cell; a full-size block touches the walls
  // at its corners, inside the 0.01 contact margin, and those contacts push it about (HRAC's
  // block also rubbed on the floor, which held it). Every block is 0.99 here.
  static constexpr double kBlockShrink = 0.99;
  // A block that only slides in x/y touches nothing below it; its slide damping (N s/m) stands
  // in for floor friction so that it stops within about mass / damping = 0.5 s when let go.
  static constexpr double kBlockDamping = 0.2;
  // Upper z limit of a falling block (HRAC: 0; see build_mjcf for why not 0).
  static constexpr double kBlockHeadroom = 0.1;

  // Builds the MJCF from the maze and extras and loads it; throws dgrl::Error naming the task and
  // the field if the protocol or extras are invalid or MuJoCo rejects the model.
  AntMazeEnv(MazeSpec maze, AntMazeExtras extras, AntMazeProtocol protocol);
  ~AntMazeEnv() override;
  AntMazeEnv(AntMazeEnv&&) noexcept;
  AntMazeEnv& operator=(AntMazeEnv&&) noexcept;
  AntMazeEnv(const AntMazeEnv&) = delete;
  AntMazeEnv& operator=(const AntMazeEnv&) = delete;

  const EnvSpec& spec() const override { return spec_; }
  // Reseeds the stream AND restarts the eval task cycle, so the state after a seeded reset
  // depends only on (seed, mode).
  GoalObs reset(uint64_t seed, ResetMode mode) override;
  GoalObs reset(ResetMode mode) override;
  // Clips the action to [-1, 1]; throws dgrl::Error on a wrong size, a non-finite value, a step
  // before the first reset, or when MuJoCo reports an unstable simulation (bad qacc, contact or
  // constraint buffer full): MuJoCo would otherwise reset the state silently.
  // terminated = success, truncated = steps >= max_episode_steps.
  StepResult step(const Vec& action) override;
  const MazeSpec* maze() const override { return &maze_; }
  MapFeatures map_features() const override;
  std::string mjcf() const override { return mjcf_; }
  // "<mt19937_64 state>|<eval episode counter>"
  std::string rng_state() const override;
  void set_rng_state(const std::string& s) override;

  const AntMazeProtocol& protocol() const { return protocol_; }
  const AntMazeExtras& extras() const { return extras_; }
  double dt() const override { return kTimestep * kFrameSkip; }
  int episode_steps() const { return steps_; }
  // The MuJoCo model and state, for renderers and tests. Changing the state between steps (e.g.
  // teleporting the ant) is allowed; call mj_forward afterwards and observe() to see it.
  const mjModel_* model() const override { return model_.get(); }
  mjData_* data() override { return data_.get(); }
  const mjData_* data() const override { return data_.get(); }
  // MujocoEnv: the tracking camera follows "torso"; the goal is empty before the first reset.
  std::string agent_body() const override { return "torso"; }
  Vec desired_goal() const override { return started_ ? goal_ : Vec{}; }
  // Observation of the current state (after a reset).
  GoalObs observe() const;
  // qpos address of a block's first joint, -1 if the block has no such joint (axis 0 x, 1 y, 2 z).
  int block_qpos(int block, int axis) const;

  // The MJCF this env would generate (used by the constructor and by tools).
  static std::string build_mjcf(const MazeSpec& maze, const AntMazeExtras& extras,
                                const std::string& model_name);

 private:
  struct ModelDeleter {
    void operator()(mjModel_* m) const;
  };
  struct DataDeleter {
    void operator()(mjData_* d) const;
  };

  void validate() const;
  bool blocked_cell(double x, double y) const;  // a block or chasm cell
  std::array<double, 2> sample_free(const Rect& box, double clearance, const char* what);
  Vec sample_box(const Vec& lo, const Vec& hi);
  GoalObs start_episode(ResetMode mode);

  MazeSpec maze_;
  AntMazeExtras extras_;
  AntMazeProtocol protocol_;
  EnvSpec spec_;
  std::string mjcf_;
  std::unique_ptr<mjModel_, ModelDeleter> model_;
  std::unique_ptr<mjData_, DataDeleter> data_;
  std::vector<std::array<int, 3>> block_qpos_;  // per block: qpos address per axis or -1
  Rng rng_;
  uint64_t eval_episodes_ = 0;  // eval resets since the last seeded reset
  Vec goal_;
  int steps_ = 0;
  bool started_ = false;
};

// One-line protocol description (EnvSpec::protocol), starting with "<name>: protocol '<variant>'".
std::string describe_protocol(const MazeSpec& maze, const AntMazeExtras& extras,
                              const AntMazeProtocol& protocol);

}  // namespace dgrl
