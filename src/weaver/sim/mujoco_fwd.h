#pragma once
/// Forward declarations of MuJoCo's model and data, for sim headers that pass them by pointer
/// without including <mujoco/mujoco.h> (which only sim's .cc files do).

struct mjModel_;
typedef struct mjModel_ mjModel;  // NOLINT(modernize-use-using): matches MuJoCo's own typedef
struct mjData_;
typedef struct mjData_ mjData;  // NOLINT(modernize-use-using): matches MuJoCo's own typedef
