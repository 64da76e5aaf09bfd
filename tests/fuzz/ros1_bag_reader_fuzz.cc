// Fuzz target: the ROS 1 bag reader (recording/ros1_bag.h) over the input's bytes, with the
// typed decoders of the topics it lists (their definitions come from the bag's connection
// records, so the definition parser is fuzzed too). Checks: a rejection is an InputError;
// every message names a listed topic and lies at an offset inside the input; a bag that reads
// whole without allow_truncated reads the same with it (the same topics, and the same messages
// in the same order, byte for byte) and with no notice. Seeds (tests/fuzz/corpus/
// ros1_bag_reader/): small bags written by python3-rosbag (make_ros1_bag.py --fuzz-seeds).
#include <vector>

#include "fuzz_common.h"
#include "vergence/recording/messages.h"
#include "vergence/recording/ros1_bag.h"

namespace {

using namespace vergence::recording;

struct Read {
  std::vector<Topic> topics;
  std::vector<std::string> messages;  // topic index, time and bytes of each
  size_t notices = 0;
};

Read ReadAll(std::string_view bytes, bool allow_truncated) {
  OpenOptions o;
  o.allow_truncated = allow_truncated;
  const std::unique_ptr<Container> bag = OpenRos1BagBytes(bytes, "fuzz.bag", o);
  Read r;
  r.topics = bag->Topics();
  std::vector<std::unique_ptr<TopicDecoder>> decoders(r.topics.size());
  Message m;
  while (bag->Next(&m)) {
    FUZZ_CHECK(m.topic >= 0 && m.topic < static_cast<int>(r.topics.size()), "topic index");
    FUZZ_CHECK(m.offset < bytes.size(), "message offset outside the input");
    r.messages.push_back(std::to_string(m.topic) + ' ' + std::to_string(m.log_time_ns) + ' ' +
                         std::string(m.data));
    auto& d = decoders[m.topic];
    if (!d) d = std::make_unique<TopicDecoder>(r.topics[m.topic]);
    switch (d->kind()) {
      case MessageKind::kTfMessage:
        d->DecodeTfMessage(m.data);
        break;
      case MessageKind::kImage:
        FUZZ_CHECK(d->DecodeImage(m.data).data.size() <= m.data.size(), "image bytes");
        break;
      case MessageKind::kCompressedImage:
        d->DecodeCompressedImage(m.data);
        break;
      case MessageKind::kCameraInfo:
        d->DecodeCameraInfo(m.data);
        break;
      case MessageKind::kPoseStamped:
        d->DecodePoseStamped(m.data);
        break;
      case MessageKind::kTransformStamped:
        d->DecodeTransformStamped(m.data);
        break;
      case MessageKind::kOther:
        break;
    }
  }
  r.notices = bag->Notices().size();
  return r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  vergence::fuzz::RunParser([&] { ReadAll(bytes, true); });
  vergence::fuzz::RunParser([&] {
    const Read strict = ReadAll(bytes, false);
    FUZZ_CHECK(strict.notices == 0, "a notice without allow_truncated");
    Read lenient;
    try {
      lenient = ReadAll(bytes, true);
    } catch (const vergence::InputError& e) {
      FUZZ_CHECK(false,
                 std::string("a bag read whole is refused with allow_truncated: ") + e.what());
    }
    FUZZ_CHECK(lenient.messages == strict.messages, "allow_truncated changed the messages");
    FUZZ_CHECK(lenient.topics.size() == strict.topics.size(), "allow_truncated changed the topics");
    FUZZ_CHECK(lenient.notices == 0, "a notice for a bag read whole");
  });
  return 0;
}
