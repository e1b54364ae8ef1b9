#include "envs/arm_distractors.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/fs.h"
#include "envs/mujoco_util.h"
#include "envs/renderer.h"

namespace dgrl {
namespace {

constexpr double kLink = 0.4;                     // both links, metres
constexpr double kBaseX = 0.0, kBaseY = -0.45;    // the shoulder
constexpr double kCellSpacing = 0.2;              // the grid's pitch
constexpr double kGridX0 = -0.2, kGridY0 = -0.1;  // cell 0's centre
constexpr double kScreenY = 0.75;                 // the screen's plane
constexpr double kScreenX = 0.55, kScreenZ0 = 0.1, kScreenZ1 = 0.8;
constexpr double kTimestep = 0.002;
constexpr float kGrey[3] = {0.45f, 0.45f, 0.45f};
constexpr float kLampRgb[ArmDistractors::kLampColours][3] = {
    {0.15f, 0.15f, 0.15f}, {1.0f, 0.55f, 0.1f}, {0.15f, 0.35f, 1.0f}, {0.2f, 0.9f, 0.25f}};
constexpr char kMagic[8] = {'D', 'G', 'R', 'L', 'A', 'R', 'M', '1'};

std::string num(double v) { return mj_num(v); }

// Joint angles that put the gripper at (x, y) (elbow bent one way for every cell).
std::array<double, 2> inverse_kinematics(double x, double y) {
  const double dx = x - kBaseX, dy = y - kBaseY;
  const double c2 =
      std::clamp((dx * dx + dy * dy - 2 * kLink * kLink) / (2 * kLink * kLink), -1.0, 1.0);
  const double q2 = std::acos(c2);
  const double q1 = std::atan2(dy, dx) - std::atan2(kLink * std::sin(q2), kLink + kLink * c2);
  return {q1, q2};
}

void hsv_to_rgb(double h, double s, double v, float* rgb) {
  h = h - std::floor(h);
  v = std::clamp(v, 0.0, 1.0);
  const double c = v * s, hp = h * 6, x = c * (1 - std::abs(std::fmod(hp, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  if (hp < 1)
    r = c, g = x;
  else if (hp < 2)
    r = x, g = c;
  else if (hp < 3)
    g = c, b = x;
  else if (hp < 4)
    g = x, b = c;
  else if (hp < 5)
    r = x, b = c;
  else
    r = c, b = x;
  const double m = v - c;
  rgb[0] = float(r + m), rgb[1] = float(g + m), rgb[2] = float(b + m);
}

void check(bool ok, const std::string& field, const std::string& range) {
  if (!ok) throw Error("arm_distractors settings: " + field + " must be " + range);
}

}  // namespace

struct ArmDistractors::Impl {
  mjModel* model = nullptr;
  mjData* data = nullptr;
  std::string xml;
  int screen_geom0 = 0, lamp_geom0 = 0, gripper_site = 0;
  std::unique_ptr<Renderer> front, top;
  ~Impl() {
    if (data) mj_deleteData(data);
    if (model) mj_deleteModel(model);
  }
};

ArmDistractors::ArmDistractors(const ArmDistractorsSettings& s, uint64_t seed)
    : s_(s), m_(std::make_unique<Impl>()), distract_rng_(derive_seed(seed, "distractors")) {
  check(s.frame_px >= 16 && s.frame_px <= 256, "frame_px", "16..256");
  check(s.screen_cols >= 1 && s.screen_cols <= 32, "screen_cols", "1..32");
  check(s.screen_rows >= 1 && s.screen_rows <= 32, "screen_rows", "1..32");
  check(s.lamps >= 1 && s.lamps <= 4, "lamps", "1..4");
  check(s.lamp_switch_prob >= 0 && s.lamp_switch_prob <= 1, "lamp_switch_prob", "in [0, 1]");
  check(s.scene_length >= 1, "scene_length", ">= 1");
  check(s.settle_seconds > 0 && s.settle_seconds <= 10, "settle_seconds", "in (0, 10]");
  seed_ = seed;
  std::ostringstream x;
  // No contacts anywhere (contype 0): the arm moves over the table, the servos alone move it.
  x << "<mujoco model=\"arm_distractors\">\n"
    << "  <compiler angle=\"radian\"/>\n"
    << "  <option timestep=\"" << num(kTimestep) << "\"/>\n"
    << "  <visual><headlight ambient=\"0.25 0.25 0.25\" diffuse=\"0.35 0.35 0.35\"/></visual>\n"
    << "  <default><geom contype=\"0\" conaffinity=\"0\"/></default>\n"
    << "  <worldbody>\n"
    << "    <light directional=\"true\" pos=\"0 -1 2\" dir=\"0 0.5 -1\" diffuse=\"0.5 0.5 0.5\"/>\n"
    << "    <geom name=\"floor\" type=\"plane\" size=\"2 2 0.1\" rgba=\"0.3 0.28 0.25 1\"/>\n"
    << "    <geom name=\"table\" type=\"box\" pos=\"0 0.1 0.01\" size=\"0.62 0.6 0.01\" "
       "rgba=\"0.62 0.6 0.55 1\"/>\n";
  for (int c = 0; c < kCells; ++c) {
    const auto p = cell_xy(c);
    x << "    <geom name=\"mark" << c << "\" type=\"box\" pos=\"" << num(p[0]) << " " << num(p[1])
      << " 0.021\" size=\"0.05 0.05 0.001\" rgba=\"0.6 0.62 0.66 1\"/>\n";
  }
  // the screen: tiles in a wall facing the front camera (-y)
  const double tw = 2 * kScreenX / s.screen_cols, th = (kScreenZ1 - kScreenZ0) / s.screen_rows;
  for (int j = 0; j < s.screen_rows; ++j)
    for (int i = 0; i < s.screen_cols; ++i)
      x << "    <geom name=\"tile" << i << "_" << j << "\" type=\"box\" pos=\""
        << num(-kScreenX + (i + 0.5) * tw) << " " << num(kScreenY) << " "
        << num(kScreenZ0 + (j + 0.5) * th) << "\" size=\"" << num(0.5 * tw) << " 0.01 "
        << num(0.5 * th) << "\"/>\n";
  // lamps: posts beside the table with a head seen by both cameras
  for (int l = 0; l < s.lamps; ++l) {
    const double lx = (l % 2 == 0 ? -0.38 : 0.38), ly = 0.42 - 0.3 * (l / 2);
    x << "    <geom name=\"post" << l << "\" type=\"cylinder\" pos=\"" << num(lx) << " " << num(ly)
      << " 0.22\" size=\"0.015 0.2\" rgba=\"0.2 0.2 0.2 1\"/>\n"
      << "    <geom name=\"lamp" << l << "\" type=\"sphere\" pos=\"" << num(lx) << " " << num(ly)
      << " 0.46\" size=\"0.07\"/>\n";
  }
  x << "    <camera name=\"front\" pos=\"0 -1.25 0.75\" xyaxes=\"1 0 0 0 0.342 0.94\" "
       "fovy=\"45\"/>\n"
    << "    <camera name=\"top\" pos=\"0 0.05 1.5\" xyaxes=\"1 0 0 0 1 0\" fovy=\"45\"/>\n"
    << "    <body name=\"upper\" pos=\"" << num(kBaseX) << " " << num(kBaseY) << " 0.07\">\n"
    << "      <joint name=\"shoulder\" type=\"hinge\" axis=\"0 0 1\" damping=\"10\" "
       "armature=\"0.01\"/>\n"
    << "      <geom type=\"cylinder\" size=\"0.05 0.04\" rgba=\"0.25 0.25 0.3 1\"/>\n"
    << "      <geom type=\"capsule\" fromto=\"0 0 0 " << num(kLink)
    << " 0 0\" size=\"0.03\" rgba=\"0.9 0.45 0.1 1\"/>\n"
    << "      <body name=\"fore\" pos=\"" << num(kLink) << " 0 0\">\n"
    << "        <joint name=\"elbow\" type=\"hinge\" axis=\"0 0 1\" damping=\"4\" "
       "armature=\"0.01\"/>\n"
    << "        <geom type=\"capsule\" fromto=\"0 0 0 " << num(kLink)
    << " 0 0\" size=\"0.025\" rgba=\"0.9 0.45 0.1 1\"/>\n"
    << "        <body name=\"gripper\" pos=\"" << num(kLink) << " 0 0\">\n"
    << "          <geom type=\"box\" size=\"0.045 0.03 0.035\" rgba=\"0.2 0.3 0.8 1\"/>\n"
    << "          <site name=\"grip\" size=\"0.01\"/>\n"
    << "        </body>\n"
    << "      </body>\n"
    << "    </body>\n"
    << "  </worldbody>\n"
    << "  <actuator>\n"
    << "    <position joint=\"shoulder\" kp=\"100\"/>\n"
    << "    <position joint=\"elbow\" kp=\"60\"/>\n"
    << "  </actuator>\n"
    << "</mujoco>\n";
  m_->xml = x.str();
  m_->model = load_mjcf(m_->xml, "arm_distractors");
  m_->data = mj_makeData(m_->model);
  m_->screen_geom0 = mj_name2id(m_->model, mjOBJ_GEOM, "tile0_0");
  m_->lamp_geom0 = mj_name2id(m_->model, mjOBJ_GEOM, "lamp0");
  m_->gripper_site = mj_name2id(m_->model, mjOBJ_SITE, "grip");
  screen_.assign(size_t(s.screen_cols) * s.screen_rows * 3, 0.f);
  lamp_.assign(s.lamps, 0);
  reset(4);
}

ArmDistractors::~ArmDistractors() = default;

const mjModel_* ArmDistractors::model() const { return m_->model; }
std::string ArmDistractors::mjcf() const { return m_->xml; }

std::array<double, 2> ArmDistractors::cell_xy(int cell) {
  return {kGridX0 + kCellSpacing * (cell % 3), kGridY0 + kCellSpacing * (cell / 3)};
}

int ArmDistractors::next_cell(int cell, int action) {
  int row = cell / 3, col = cell % 3;
  if (action == 0) col = std::max(0, col - 1);
  if (action == 1) col = std::min(2, col + 1);
  if (action == 2) row = std::min(2, row + 1);
  if (action == 3) row = std::max(0, row - 1);
  return 3 * row + col;
}

std::array<double, 2> ArmDistractors::gripper_xy() const {
  const double* p = m_->data->site_xpos + 3 * m_->gripper_site;
  return {p[0], p[1]};
}

int ArmDistractors::scene() const { return int(sample_ / s_.scene_length); }

void ArmDistractors::reset(int cell) {
  if (cell < 0 || cell >= kCells) throw Error("ArmDistractors::reset: cell must be 0..8");
  mj_resetData(m_->model, m_->data);
  const auto p = cell_xy(cell);
  const auto q = inverse_kinematics(p[0], p[1]);
  for (int k = 0; k < 2; ++k) m_->data->qpos[k] = m_->data->ctrl[k] = q[k];
  mj_forward(m_->model, m_->data);
  cell_ = cell;
  sample_ = 0;
  distract_rng_ = Rng(derive_seed(seed_, "distractors"));
  for (int& l : lamp_) l = int(distract_rng_.index(kLampColours));
  redraw_scene();
  update_distractors();
}

int ArmDistractors::step(int action) {
  if (action < 0 || action >= kActions)
    throw Error("ArmDistractors::step: action " + std::to_string(action) + " is not 0..3");
  cell_ = next_cell(cell_, action);
  const auto p = cell_xy(cell_);
  const auto q = inverse_kinematics(p[0], p[1]);
  for (int k = 0; k < 2; ++k) m_->data->ctrl[k] = q[k];
  const int n = int(std::lround(s_.settle_seconds / kTimestep));
  for (int i = 0; i < n; ++i) mj_step(m_->model, m_->data);
  ++sample_;
  if (sample_ % s_.scene_length == 0) redraw_scene();
  for (int& l : lamp_)
    if (distract_rng_.uniform() < s_.lamp_switch_prob) l = int(distract_rng_.index(kLampColours));
  update_distractors();
  return cell_;
}

void ArmDistractors::redraw_scene() {
  hue0_ = distract_rng_.uniform();
  walker_x0_ = distract_rng_.uniform(0, s_.screen_cols - 1);
  walker_v_ = distract_rng_.uniform(0.15, 0.4) * (distract_rng_.uniform() < 0.5 ? -1 : 1);
  wave_ = distract_rng_.uniform(0.3, 1.0);
}

void ArmDistractors::update_distractors() {
  const double tau = double(sample_ % s_.scene_length);
  // the walker goes back and forth across the screen
  const double span = std::max(1, s_.screen_cols - 1);
  double wx = std::fmod(std::abs(walker_x0_ + walker_v_ * tau), 2 * span);
  if (wx > span) wx = 2 * span - wx;
  const int body_rows = std::max(1, (4 * s_.screen_rows) / 5);
  for (int j = 0; j < s_.screen_rows; ++j) {
    for (int i = 0; i < s_.screen_cols; ++i) {
      float* rgb = screen_.data() + 3 * (size_t(j) * s_.screen_cols + i);
      if (std::abs(i - wx) < 0.8 && j < body_rows) {
        rgb[0] = 0.08f, rgb[1] = 0.06f, rgb[2] = 0.05f;
        continue;
      }
      const double hue = hue0_ + 0.15 * std::sin(wave_ * i + 0.3 * tau);
      const double val = 0.55 + 0.3 * std::sin(1.3 * wave_ * j - 0.25 * tau + 0.2 * i) +
                         0.1 * (distract_rng_.uniform() - 0.5);
      hsv_to_rgb(hue, 0.8, val, rgb);
    }
  }
}

void ArmDistractors::apply_colours(bool clean) {
  const int tiles = s_.screen_cols * s_.screen_rows;
  for (int t = 0; t < tiles; ++t)
    for (int k = 0; k < 3; ++k)
      m_->model->geom_rgba[4 * (m_->screen_geom0 + t) + k] = clean ? kGrey[k] : screen_[3 * t + k];
  for (int l = 0; l < s_.lamps; ++l) {
    // lamp l's head is two geoms after lamp l - 1's (post, head)
    const int g = m_->lamp_geom0 + 2 * l;
    for (int k = 0; k < 3; ++k) m_->model->geom_rgba[4 * g + k] = kLampRgb[clean ? 0 : lamp_[l]][k];
  }
}

std::vector<uint8_t> ArmDistractors::observe(bool clean) {
  apply_colours(clean);
  if (!m_->front) {
    RenderSettings rs;
    rs.width = rs.height = s_.frame_px;
    rs.camera = "model:front";
    m_->front = std::make_unique<Renderer>(rs);
    rs.camera = "model:top";
    m_->top = std::make_unique<Renderer>(rs);
  }
  std::vector<uint8_t> out = m_->front->render(m_->model, m_->data);
  const std::vector<uint8_t> top = m_->top->render(m_->model, m_->data);
  out.insert(out.end(), top.begin(), top.end());
  return out;
}

ArmDistractorsData generate_arm_distractors(const ArmDistractorsSettings& s, int samples,
                                            uint64_t seed) {
  if (samples < 2) throw Error("arm_distractors data: samples must be >= 2");
  ArmDistractors env(s, seed);
  Rng actions(derive_seed(seed, "actions"));
  ArmDistractorsData d;
  d.settings = s;
  d.seed = seed;
  d.samples = samples;
  const size_t fb = d.frame_bytes();
  d.frames.reserve(fb * samples);
  d.clean.reserve(fb * samples);
  env.reset(4);
  for (int t = 0; t < samples; ++t) {
    const auto f = env.observe(false);
    const auto c = env.observe(true);
    d.frames.insert(d.frames.end(), f.begin(), f.end());
    d.clean.insert(d.clean.end(), c.begin(), c.end());
    d.cell.push_back(int8_t(env.cell()));
    for (int l : env.lamp_colours()) d.lamp.push_back(int8_t(l));
    d.scene.push_back(int16_t(env.scene()));
    if (t + 1 < samples) {
      const int a = int(actions.index(ArmDistractors::kActions));
      d.action.push_back(int8_t(a));
      env.step(a);
    } else {
      d.action.push_back(-1);
    }
  }
  return d;
}

void save_arm_distractors(const ArmDistractorsData& d, const std::string& dir) {
  namespace fs = std::filesystem;
  if (fs::exists(dir))
    throw Error("arm_distractors data: " + dir + " exists (choose a new --out or remove it)");
  const std::string tmp = dir + ".tmp";
  fs::remove_all(tmp);
  make_dirs(tmp);
  {
    std::ofstream f(tmp + "/data.bin", std::ios::binary);
    const int32_t head[4] = {d.settings.frame_px, d.samples, d.settings.lamps,
                             ArmDistractors::kViews};
    f.write(kMagic, sizeof kMagic);
    f.write(reinterpret_cast<const char*>(head), sizeof head);
    f.write(reinterpret_cast<const char*>(d.frames.data()), std::streamsize(d.frames.size()));
    f.write(reinterpret_cast<const char*>(d.clean.data()), std::streamsize(d.clean.size()));
    f.write(reinterpret_cast<const char*>(d.cell.data()), std::streamsize(d.cell.size()));
    f.write(reinterpret_cast<const char*>(d.action.data()), std::streamsize(d.action.size()));
    f.write(reinterpret_cast<const char*>(d.lamp.data()), std::streamsize(d.lamp.size()));
    f.write(reinterpret_cast<const char*>(d.scene.data()),
            std::streamsize(d.scene.size() * sizeof(int16_t)));
    if (!f) throw Error("arm_distractors data: cannot write " + tmp + "/data.bin");
  }
  std::ostringstream csv;
  csv << "t,cell,action";
  for (int l = 0; l < d.settings.lamps; ++l) csv << ",lamp" << l;
  csv << ",scene\n";
  for (int t = 0; t < d.samples; ++t) {
    csv << t << "," << int(d.cell[t]) << "," << int(d.action[t]);
    for (int l = 0; l < d.settings.lamps; ++l)
      csv << "," << int(d.lamp[size_t(t) * d.settings.lamps + l]);
    csv << "," << d.scene[t] << "\n";
  }
  write_file_atomic(tmp + "/samples.csv", csv.str());
  const ArmDistractorsSettings& s = d.settings;
  nlohmann::json meta = {
      {"task", "arm_distractors"},
      {"seed", d.seed},
      {"samples", d.samples},
      {"frame_px", s.frame_px},
      {"views", {"front", "top"}},
      {"screen_cols", s.screen_cols},
      {"screen_rows", s.screen_rows},
      {"lamps", s.lamps},
      {"lamp_switch_prob", s.lamp_switch_prob},
      {"scene_length", s.scene_length},
      {"settle_seconds", s.settle_seconds},
      {"actions", "0 left (-x), 1 right (+x), 2 up (+y), 3 down (-y); uniform random walk"}};
  write_file_atomic(tmp + "/meta.json", meta.dump(2) + "\n");
  fs::rename(tmp, dir);
}

ArmDistractorsData load_arm_distractors(const std::string& dir) {
  const std::string path = dir + "/data.bin";
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(path + ": cannot open (make it with `dgrl demo distractors-data --out DIR`)");
  char magic[8];
  int32_t head[4];
  f.read(magic, sizeof magic);
  f.read(reinterpret_cast<char*>(head), sizeof head);
  if (!f || std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    throw Error(path + ": not an arm_distractors data file (bad header)");
  if (head[0] < 16 || head[0] > 256 || head[1] < 2 || head[2] < 1 || head[2] > 4 ||
      head[3] != ArmDistractors::kViews)
    throw Error(path + ": header out of range (frame_px, samples, lamps, views)");
  ArmDistractorsData d;
  d.settings.frame_px = head[0];
  d.samples = head[1];
  d.settings.lamps = head[2];
  const size_t n = d.samples, fb = d.frame_bytes();
  d.frames.resize(fb * n);
  d.clean.resize(fb * n);
  d.cell.resize(n);
  d.action.resize(n);
  d.lamp.resize(n * d.settings.lamps);
  d.scene.resize(n);
  f.read(reinterpret_cast<char*>(d.frames.data()), std::streamsize(d.frames.size()));
  f.read(reinterpret_cast<char*>(d.clean.data()), std::streamsize(d.clean.size()));
  f.read(reinterpret_cast<char*>(d.cell.data()), std::streamsize(n));
  f.read(reinterpret_cast<char*>(d.action.data()), std::streamsize(n));
  f.read(reinterpret_cast<char*>(d.lamp.data()), std::streamsize(d.lamp.size()));
  f.read(reinterpret_cast<char*>(d.scene.data()), std::streamsize(n * sizeof(int16_t)));
  if (!f) throw Error(path + ": truncated (" + std::to_string(n) + " samples in its header)");
  for (size_t t = 0; t < n; ++t) {
    if (d.cell[t] < 0 || d.cell[t] >= ArmDistractors::kCells || d.action[t] < -1 ||
        d.action[t] >= ArmDistractors::kActions)
      throw Error(path + ": sample " + std::to_string(t) + " has a cell or action out of range");
  }
  const std::string meta_path = dir + "/meta.json";
  if (file_exists(meta_path)) {
    const auto meta = nlohmann::json::parse(read_file(meta_path), nullptr, false);
    if (!meta.is_discarded()) {
      d.seed = meta.value("seed", uint64_t(0));
      d.settings.screen_cols = meta.value("screen_cols", d.settings.screen_cols);
      d.settings.screen_rows = meta.value("screen_rows", d.settings.screen_rows);
      d.settings.lamp_switch_prob = meta.value("lamp_switch_prob", d.settings.lamp_switch_prob);
      d.settings.scene_length = meta.value("scene_length", d.settings.scene_length);
      d.settings.settle_seconds = meta.value("settle_seconds", d.settings.settle_seconds);
    }
  }
  return d;
}

}  // namespace dgrl
