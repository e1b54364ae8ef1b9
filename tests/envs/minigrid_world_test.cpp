#include "envs/minigrid_world.h"

#include <gtest/gtest.h>

#include "core/rng.h"
#include "envs/key_corridor.h"
#include "test_util.h"

namespace dgrl {
namespace {

// An open 9 x 9 room with walls around, the agent at (4, 4) facing right.
MiniGridWorld open_room() {
  MiniGridWorld w(9, 9);
  w.wall_rect(0, 0, 9, 9);
  w.agent_x = 4;
  w.agent_y = 4;
  w.dir = 0;
  return w;
}

std::array<uint8_t, 3> view_at(const MiniGridWorld& w, int vx, int vy) {
  uint8_t o[kMgObsSize];
  w.observe(o);
  const uint8_t* c = o + (vx * kMgView + vy) * 3;
  return {{c[0], c[1], c[2]}};
}

TEST(MiniGridWorld, ObservationPlacesCellsWhereGetViewCoordsSays) {
  // generated levels, every agent cell and direction: each visible cell's encoding is the world
  // cell that MiniGrid's get_view_coords maps there (an independent formula from slice+rotate)
  Rng rng(1);
  int checked = 0;
  for (int level = 0; level < 5; ++level) {
    MiniGridWorld w = generate_key_corridor({}, rng).world;
    for (int y = 1; y < w.height - 1; ++y)
      for (int x = 1; x < w.width - 1; ++x) {
        if (!w.empty(x, y)) continue;
        w.agent_x = x;
        w.agent_y = y;
        for (int d = 0; d < 4; ++d) {
          w.dir = d;
          uint8_t o[kMgObsSize];
          w.observe(o);
          for (int wy = y - 7; wy <= y + 7; ++wy)
            for (int wx = x - 7; wx <= x + 7; ++wx) {
              const auto v = w.view_coords(wx, wy);
              if (v[0] < 0 || v[1] < 0 || v[0] >= 7 || v[1] >= 7) continue;
              const uint8_t* c = o + (v[0] * 7 + v[1]) * 3;
              if (c[0] == kMgUnseen) continue;
              if (wx == x && wy == y) {
                EXPECT_EQ(c[0], kMgEmpty);  // the agent's own cell shows what it carries
                continue;
              }
              const MgCell m = w.inside(wx, wy) ? w.at(wx, wy) : kMgWallCell;
              ASSERT_EQ(c[0], m.type) << wx << "," << wy << " dir " << d;
              EXPECT_EQ(c[1], m.type == kMgEmpty ? 0 : m.color);
              EXPECT_EQ(c[2], m.type == kMgDoor ? m.state : 0);
              ++checked;
            }
        }
      }
  }
  EXPECT_GT(checked, 5000);
}

TEST(MiniGridWorld, WallsAndClosedDoorsHideWhatIsBehind) {
  MiniGridWorld w = open_room();
  EXPECT_EQ(view_at(w, 3, 5), (std::array<uint8_t, 3>{{kMgEmpty, 0, 0}}));       // in front
  EXPECT_EQ(view_at(w, 3, 2), (std::array<uint8_t, 3>{{kMgWall, kMgGrey, 0}}));  // x = 8
  EXPECT_EQ(view_at(w, 3, 1), (std::array<uint8_t, 3>{{kMgUnseen, 0, 0}}));      // behind it
  // a closed door in the open: MiniGrid's process_vis sweeps rows sideways and diagonally, so
  // the cell behind it shows through the door's open neighbours
  w.at(5, 4) = {kMgDoor, kMgBlue, kMgClosed};
  EXPECT_EQ(view_at(w, 3, 5), (std::array<uint8_t, 3>{{kMgDoor, kMgBlue, kMgClosed}}));
  EXPECT_EQ(view_at(w, 3, 4)[0], kMgEmpty);
  // the door in a wall: everything behind is hidden until it opens
  for (int y = 1; y < 8; ++y)
    if (y != 4) w.at(5, y) = kMgWallCell;
  for (int vx = 0; vx < 7; ++vx)
    for (int vy = 0; vy < 5; ++vy) EXPECT_EQ(view_at(w, vx, vy)[0], kMgUnseen) << vx << vy;
  w.at(5, 4).state = kMgOpen;
  EXPECT_EQ(view_at(w, 3, 4)[0], kMgEmpty);
  EXPECT_EQ(view_at(w, 0, 0)[0], kMgUnseen);  // the far corner: still behind the wall
  w.carrying = {kMgKey, kMgRed, 0};
  EXPECT_EQ(view_at(w, 3, 6), (std::array<uint8_t, 3>{{kMgKey, kMgRed, 0}}));
}

TEST(MiniGridWorld, StepsFollowMiniGridsRules) {
  MiniGridWorld w = open_room();
  w.step(kMgLeft);
  EXPECT_EQ(w.dir, 3);
  w.step(kMgRight);
  w.step(kMgRight);
  EXPECT_EQ(w.dir, 1);
  w.step(kMgLeft);
  w.at(5, 4) = {kMgDoor, kMgYellow, kMgLocked};
  w.step(kMgForward);
  EXPECT_EQ(w.agent_x, 4);  // a locked door blocks
  w.step(kMgToggle);
  EXPECT_EQ(w.at(5, 4).state, kMgLocked);  // no key
  w.carrying = {kMgKey, kMgBlue, 0};
  w.step(kMgToggle);
  EXPECT_EQ(w.at(5, 4).state, kMgLocked);  // a key of another colour
  w.carrying = {kMgKey, kMgYellow, 0};
  w.step(kMgToggle);
  EXPECT_EQ(w.at(5, 4).state, kMgOpen);
  w.step(kMgForward);
  EXPECT_EQ(w.agent_x, 5);  // on the open door
  w.step(kMgDrop);
  EXPECT_EQ(w.at(6, 4), (MgCell{kMgKey, kMgYellow, 0}));
  EXPECT_EQ(w.carrying.type, kMgEmpty);
  w.at(6, 4) = {kMgBall, kMgGreen, 0};
  MgStepEvents ev = w.step(kMgPickup);
  EXPECT_TRUE(ev.picked_up);
  EXPECT_EQ(w.carrying, (MgCell{kMgBall, kMgGreen, 0}));
  EXPECT_TRUE(w.empty(6, 4));
  w.at(6, 4) = {kMgKey, kMgRed, 0};
  EXPECT_FALSE(w.step(kMgPickup).picked_up);  // hands full
  w.step(kMgForward);
  EXPECT_EQ(w.agent_x, 5);  // objects block
  w.step(kMgDone);
  EXPECT_EQ(w.step_count, 14);
  EXPECT_NE(error_of([&] { w.step(7); }).find("unknown action 7"), std::string::npos);
  // an unlocked closed door toggles open and closed
  w.at(4, 3) = {kMgDoor, kMgPurple, kMgClosed};
  w.agent_x = 4;
  w.agent_y = 4;
  w.dir = 3;
  w.step(kMgToggle);
  EXPECT_EQ(w.at(4, 3).state, kMgOpen);
  w.step(kMgToggle);
  EXPECT_EQ(w.at(4, 3).state, kMgClosed);
}

}  // namespace
}  // namespace dgrl
