#pragma once
// Moved to core (MJCF generation needs it too); kept so older includes build.
#include "core/xml.h"
