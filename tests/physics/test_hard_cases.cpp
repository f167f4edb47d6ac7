#include "physics_util.h"
