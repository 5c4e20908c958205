/* placeholder: implemented in a following commit */
typedef int mps_placeholder_scene_;
