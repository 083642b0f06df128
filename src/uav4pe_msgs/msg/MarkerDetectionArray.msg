# The ArUco markers found in one camera image, published by the vision node for every processed frame (an empty
# list when none was found), so that a listener can tell "seen nothing" from "no frame processed".

std_msgs/Header header           # stamp: stamp of the image; frame_id: the map frame ("map") of the positions
string image_frame_id            # frame_id of the image the corner pixels refer to
uint32 image_width               # width of that image, pixels
uint32 image_height              # height of that image, pixels
float32 pose_age_s               # wall seconds the vision node waited for tf2 to give the camera pose at the image
                                 # stamp (map -> camera frame); -1 if it gave none (the markers are then not located)
MarkerDetection[] markers        # the detected markers, any id
