# The ground under the UAV as the downward camera sees it, published by the vision node (uav4pe_vision) for every
# processed frame. Red ground is dangerous, green ground safe, anything else unknown (HSV thresholds of
# uav4pe_vision.surface). Fractions are of image pixels, 0..1.

# Surface types (numbered as the map cell codes and the original vision node's surface_type)
int8 SAFE=0          # the central window is mostly safe (green) ground and holds no sizeable dangerous part
int8 UNKNOWN=1       # neither: neutral floor, mixed ground, or nothing recognisable
int8 DANGEROUS=-3    # a sizeable part of the central window is dangerous (red) ground

std_msgs/Header header           # stamp: stamp of the image; frame_id: frame_id of the image
int8 surface_type                # one of the constants above, decided over the central window
float32 roi_safe_fraction        # fraction of the central window's pixels classified safe (green), 0..1
float32 roi_dangerous_fraction   # fraction of the central window's pixels classified dangerous (red), 0..1
float32 view_safe_fraction       # fraction of the whole image classified safe, 0..1
float32 view_dangerous_fraction  # fraction of the whole image classified dangerous, 0..1
float32 roi_fraction             # side of the central window as a fraction of the image width and height, 0..1
