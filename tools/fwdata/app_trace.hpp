// pvg-fwdata app: the controller app's end-to-end trace for the firmware app test.
//
// Takes a packed image (`pvg pack`), installs it into slot 0 of a flash region with the
// board's geometry through the core's A/B slot code (the region file is linked into the
// firmware as its image flash), boots the same ControllerApp on the host from that
// flash, against the host's simulated CiA 402 drives and joint plant on a simulated
// bus, and records every poll at which frames moved or the app's state changed: the
// clock, the frames the app received (the scripted drive feedback the firmware replays),
// the frames it sent and its state after the poll (the expected outputs).
#pragma once

namespace pvg::fwdata {

int app_trace_main(int argc, char** argv);

}  // namespace pvg::fwdata
