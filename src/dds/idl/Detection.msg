# rangesift_msgs/msg/Detection: what a ROS 2 package needs to subscribe to rangesiftd's /rangesift/detections.
# Must stay field-for-field identical to Detection.idl (same order, same types).
uint64 result_seq      # per daemon run, +1 per result (gaps = lost results)
uint64 sid             # running segment id
uint64 frame_id        # colour frame the segment came from
int32 object_id        # database object index, -1 = none
string object_name     # database object name, "" = none
int32 runner_up_id
uint32 votes
uint32 runner_up_votes
uint32 descriptors     # SIFT descriptors of the segment
int32 box_x            # box in colour-image pixels
int32 box_y
int32 box_w
int32 box_h
float32 range_mm       # median range of the segment
float32 scale          # rescale factor applied (1 = none)
int64 t_capture_ns     # colour frame capture, CLOCK_MONOTONIC of the daemon's host
int64 t_publish_ns     # when the result was published
uint32 flags           # bits as in the UDP datagram (docs/protocol.md)
