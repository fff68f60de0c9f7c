#pragma once

// The proxies carried along the flow: the identity proxy where a clip has no DensePose, and the
// rigid tracking of any proxy along the flow. Internal to core/prepare (PreparedClip.h declares
// trackProxyAlongFlow for the tests).

#include "prepare/PreparedClip.h"

namespace weft {

//! Without DensePose: frame 0's pixel positions, carried to later frames along the backward flow.
void identityProxy(PreparedClip& p);

}  // namespace weft
