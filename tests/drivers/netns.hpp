#pragma once
// Puts the whole test process into a private network namespace with only `lo` up, before any thread exists:
// GigE Vision discovery broadcasts on every interface and must never reach the host's network.
// Returns false (with a reason on stderr) if that is impossible, e.g. without CAP_SYS_ADMIN.
namespace rangesift::testing {

bool enter_private_netns();

}  // namespace rangesift::testing
