#pragma once
// Headless rendering of the MuJoCo envs, one header per part; this one includes them all:
//   envs/gl_context.h     GL backends (EGL, OSMesa, loaded at run time) and offscreen contexts
//   envs/renderer.h       Renderer (RGB frames, markers), StateSnapshot, measure_render_fps
//   envs/png.h            write_png / read_png
//   envs/video.h          VideoWriter (MP4 through ffmpeg)
//   envs/image_obs_env.h  ImageObsEnv (observations with a rendered frame)
#include "envs/gl_context.h"
#include "envs/image_obs_env.h"
#include "envs/png.h"
#include "envs/renderer.h"
#include "envs/video.h"
