// nadine-vision-people-video: writes the two-people test video (test/people_video.h) to a file,
// for playing it into the mesh by hand:
//
//   nadine-vision-people-video /tmp/people.avi
//   NADINE__sensors__video__enabled=true NADINE__sensors__video__source=file
//     NADINE__sensors__video__path=/tmp/people.avi sensor-gateway &     (one command line)
//   vision &  nadine spy echo perception/user_state
#include <cstdio>

#include "../test/people_video.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: nadine-vision-people-video OUT.avi\n");
    return 2;
  }
  if (auto written = nadine::vision::test::write_people_video(argv[1]); !written) {
    std::fprintf(stderr, "%s\n", written.error().describe().c_str());
    return 1;
  }
  std::printf("%s: 270 frames, 640x480, 15 fps: A 4 s, empty 3 s, B 4 s, empty 3 s, A 4 s\n", argv[1]);
  return 0;
}
