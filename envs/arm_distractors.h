#pragma once
// ArmDistractors: the simulated counterpart of the seed's robot experiment with visual background
// distractors (its appendix B and Figure 11). The seed filmed a real arm moving over a grid of 9
// positions with a TV playing a video and flashing lamps behind it, from a front and a top
// camera, 14,000 samples after high-level moves left, right, up and down. Here:
//
//   arm     a two-link planar arm (MuJoCo 2.2 physics: hinge joints about z, position servos)
//           whose gripper moves between the 9 cells of a 3 x 3 grid on a table; a move is one of
//           4 actions (0 left -x, 1 right +x, 2 up +y, 3 down -y), a move off the grid leaves the
//           arm where it is. Each move sets the servo targets to the target cell's inverse
//           kinematics and steps the physics for settle_seconds, so the frames show the arm where
//           the physics put it (within 0.01 of the cell centre: tested).
//   screen  a wall of screen_cols x screen_rows tiles behind the table playing a procedural video:
//           scenes of scene_length samples, each with its own palette and a dark "person"
//           walking across; every tile's colour changes every sample.
//   lamps   `lamps` lamps on posts beside the table, each off, orange, blue or green; each redraws
//           its colour with probability lamp_switch_prob per sample.
//   cameras "front" (behind the grid's near edge, 27 degrees down: table, arm, screen, lamps) and
//           "top" (straight down: table, arm, lamp heads; the screen is out of view), each
//           frame_px x frame_px RGB through envs/renderer.h (camera "model:front" / "model:top").
//
// The distractors (screen and lamps) are driven by their own random stream, derived from the
// seed, and by the sample index alone: whatever the arm does, the same seed gives the same
// distractors (tested). A "clean" frame is the same scene with the screen a uniform grey and the
// lamps off: what a representation that ignores the distractors could reconstruct.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/rng.h"

struct mjModel_;
struct mjData_;

namespace dgrl {

struct ArmDistractorsSettings {
  int frame_px = 48;              // each camera's frames are frame_px x frame_px RGB (16..256)
  int screen_cols = 8;            // tiles of the screen, across
  int screen_rows = 5;            // tiles of the screen, up
  int lamps = 2;                  // 1..4
  double lamp_switch_prob = 0.2;  // per sample and lamp: redraw its colour (uniform over 4)
  int scene_length = 40;          // samples per video scene (a cut: new palette, new walker)
  double settle_seconds = 0.6;    // physics time per move (the servos settle within it)
};

class ArmDistractors {
 public:
  static constexpr int kCells = 9;        // 3 x 3; cell = 3 * row + col, row 0 nearest the front
  static constexpr int kActions = 4;      // 0 left, 1 right, 2 up (+y, away from the front), 3 down
  static constexpr int kViews = 2;        // front, top
  static constexpr int kLampColours = 4;  // 0 off, 1 orange, 2 blue, 3 green

  // Throws dgrl::Error naming the field for settings out of range.
  ArmDistractors(const ArmDistractorsSettings& s, uint64_t seed);
  ~ArmDistractors();
  ArmDistractors(const ArmDistractors&) = delete;
  ArmDistractors& operator=(const ArmDistractors&) = delete;

  // The arm settled at `cell` (0..8), the distractors at sample 0 of the seed's stream.
  void reset(int cell);
  // Moves the arm (physics for settle_seconds) and advances the distractors one sample; returns
  // the new cell. Throws dgrl::Error for an action outside 0..3.
  int step(int action);

  int cell() const { return cell_; }
  int64_t sample() const { return sample_; }  // samples since reset: the video's time
  // The cell a move leads to from `cell` (itself at the grid's edge).
  static int next_cell(int cell, int action);
  // The gripper's position (world x, y) and a cell's centre.
  std::array<double, 2> gripper_xy() const;
  static std::array<double, 2> cell_xy(int cell);

  // The distractors' state now: screen tile colours (cols x rows x RGB, in [0, 1]) and each
  // lamp's colour index.
  const std::vector<float>& screen_rgb() const { return screen_; }
  const std::vector<int>& lamp_colours() const { return lamp_; }
  int scene() const;  // the video scene now (sample / scene_length)

  // The views now, front then top: kViews x frame_px x frame_px x 3 bytes (rows top-down).
  // clean = true draws the screen grey and the lamps off.
  std::vector<uint8_t> observe(bool clean = false);

  const ArmDistractorsSettings& settings() const { return s_; }
  const mjModel_* model() const;
  std::string mjcf() const;

 private:
  void redraw_scene();
  void update_distractors();
  void apply_colours(bool clean);

  struct Impl;
  ArmDistractorsSettings s_;
  std::unique_ptr<Impl> m_;
  uint64_t seed_ = 0;
  Rng distract_rng_;
  int cell_ = 4;
  int64_t sample_ = 0;
  std::vector<float> screen_;
  std::vector<int> lamp_;
  // the current scene's video parameters
  double hue0_ = 0, walker_x0_ = 0, walker_v_ = 0, wave_ = 0;
};

// An offline data set of the task: a uniform random walk of the arm (its own stream, derived from
// the seed), one sample after each move. Arrays are indexed by sample t.
struct ArmDistractorsData {
  ArmDistractorsSettings settings;
  uint64_t seed = 0;
  int samples = 0;
  std::vector<uint8_t> frames;  // samples x kViews x px x px x 3
  std::vector<uint8_t> clean;   // the same frames with the distractors off
  std::vector<int8_t> cell;     // the true state, 0..8
  std::vector<int8_t> action;   // the move from sample t to t + 1 (-1 at the last sample)
  std::vector<int8_t> lamp;     // samples x lamps, the lamp colours
  std::vector<int16_t> scene;   // the video scene
  size_t frame_bytes() const {
    return size_t(ArmDistractors::kViews) * settings.frame_px * settings.frame_px * 3;
  }
};

// Generates `samples` (>= 2) samples; the arm starts at the centre cell.
ArmDistractorsData generate_arm_distractors(const ArmDistractorsSettings& s, int samples,
                                            uint64_t seed);
// DIR/data.bin (frames and labels, a small header), DIR/samples.csv (t, cell, action, lamps,
// scene) and DIR/meta.json, written into DIR.tmp and renamed to DIR at the end, so DIR is whole
// or absent. Throws dgrl::Error when DIR exists.
void save_arm_distractors(const ArmDistractorsData& d, const std::string& dir);
// Reads DIR/data.bin; throws dgrl::Error naming the file and what is wrong.
ArmDistractorsData load_arm_distractors(const std::string& dir);

}  // namespace dgrl
