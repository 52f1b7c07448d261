// Recording format: round trip, compression, and damage (cut, flipped bytes, wrong version) reported with the
// index of the last good record.
#include <gtest/gtest.h>
#include <unistd.h>

#include <random>

#include "record/codec.hpp"
#include "record/crc32c.hpp"
#include "record/reader.hpp"
#include "record/writer.hpp"
#include "record_test_util.hpp"

namespace rangesift::record {
namespace {

using namespace testing;

TEST(Crc32c, KnownVectorAndHardwareMatchesPortable) {
  const std::string check = "123456789";
  auto bytes = std::as_bytes(std::span(check.data(), check.size()));
  EXPECT_EQ(crc32c(bytes), 0xe3069283u);  // the CRC-32C check value (RFC 3720)
  EXPECT_EQ(crc32c_portable(bytes), 0xe3069283u);
  std::vector<std::byte> big(10007);
  std::mt19937 rng(1);
  for (auto& b : big) b = static_cast<std::byte>(rng());
  EXPECT_EQ(crc32c(big), crc32c_portable(big));
  EXPECT_EQ(crc32c(std::span(big).subspan(500), crc32c(std::span(big).first(500))), crc32c(big));
}

void expect_round_trip(const WriterOptions& options) {
  const auto path = temp_path("round_trip.rsrec");
  write_recording(path, 10, options);
  auto reader = Reader::open(path);
  ASSERT_TRUE(reader) << reader.error().message();
  const auto hdr = two_stream_header();
  const auto& got = (*reader)->header();
  ASSERT_EQ(got.streams.size(), 2u);
  EXPECT_EQ(got.streams[1].name, "tof");
  EXPECT_EQ(got.streams[1].format, PixelFormat::range_u16);
  EXPECT_EQ(got.streams[0].width, 32);
  EXPECT_DOUBLE_EQ(got.streams[0].intrinsics.fx, 525);
  EXPECT_EQ(got.streams[0].calibration, "fx=525\n");
  EXPECT_EQ(got.config_text, hdr.config_text);
  EXPECT_EQ(got.created_unix_ns, hdr.created_unix_ns);
  FrameView f;
  for (std::uint64_t i = 0; i < 20; ++i) {
    ASSERT_EQ((*reader)->next(f), ParseStatus::ok) << (*reader)->message();
    const auto& s = hdr.streams[i % 2];
    const auto want = test_record(s, i / 2, 20'000'000);
    EXPECT_EQ(f.index, i);
    EXPECT_EQ(f.meta.stream_id, s.id);
    EXPECT_EQ(f.meta.frame_id, want.frame_id);
    EXPECT_EQ(f.meta.t_capture_ns, want.t_capture_ns);
    EXPECT_EQ(f.meta.t_dequeue_ns, want.t_dequeue_ns);
    auto img = test_image(s, i / 2);
    ASSERT_EQ(f.image.size(), img.size());
    EXPECT_TRUE(std::equal(img.begin(), img.end(), f.image.begin()));
  }
  EXPECT_EQ((*reader)->next(f), ParseStatus::end);
  const auto report = (*reader)->scan();
  EXPECT_EQ(report.status, ParseStatus::end);
  EXPECT_EQ(report.good_records, 20u);
  EXPECT_EQ(report.per_stream.at(0), 10u);
  EXPECT_EQ(report.per_stream.at(1), 10u);
}

TEST(RecordFormat, RoundTripUncompressed) { expect_round_trip({}); }

TEST(RecordFormat, RoundTripWithTinyBufferWritesDirect) {
  WriterOptions o;
  o.buffer_bytes = 256;  // smaller than one record: every record bypasses the buffer
  expect_round_trip(o);
}

TEST(RecordFormat, RoundTripZstd) {
  if (!zstd_available()) GTEST_SKIP() << "built without zstd";
  WriterOptions o;
  o.codec = Codec::zstd;
  expect_round_trip(o);
  o.buffer_bytes = 256;
  expect_round_trip(o);
}

TEST(RecordFormat, StridedImagesAreStoredPacked) {
  const auto path = temp_path("strided.rsrec");
  const auto hdr = two_stream_header(4, 3);
  auto w = Writer::create(path, hdr);
  ASSERT_TRUE(w);
  std::vector<std::byte> img(3 * 16, std::byte{0xee});  // stride 16 > 12 bytes per row
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 12; ++x) img[static_cast<std::size_t>(y * 16 + x)] = static_cast<std::byte>(y * 12 + x);
  auto rec = test_record(hdr.streams[0], 0, 1);
  rec.width = 4;
  rec.height = 3;
  ASSERT_TRUE((*w)->append(rec, img, 16));
  ASSERT_TRUE((*w)->close());
  auto r = Reader::open(path);
  ASSERT_TRUE(r);
  FrameView f;
  ASSERT_EQ((*r)->next(f), ParseStatus::ok);
  ASSERT_EQ(f.image.size(), 36u);
  for (std::size_t k = 0; k < 36; ++k) EXPECT_EQ(std::to_integer<int>(f.image[k]), static_cast<int>(k));
}

TEST(RecordFormat, WriterRejectsUnknownStreamAndShortImage) {
  const auto path = temp_path("reject.rsrec");
  const auto hdr = two_stream_header();
  auto w = Writer::create(path, hdr);
  ASSERT_TRUE(w);
  auto rec = test_record(hdr.streams[0], 0, 1);
  rec.stream_id = 9;
  auto img = test_image(hdr.streams[0], 0);
  auto s = (*w)->append(rec, img);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().what().find("stream id 9"), std::string::npos);
  rec.stream_id = 0;
  img.resize(10);
  EXPECT_FALSE((*w)->append(rec, img));
}

TEST(RecordFormat, UnclosedFileReadsEveryRecord) {
  const auto path = temp_path("unclosed.rsrec");
  write_recording(path, 5, {}, 20'000'000, /*close=*/false);
  auto r = Reader::open(path);
  ASSERT_TRUE(r);
  const auto report = (*r)->scan();
  EXPECT_EQ(report.status, ParseStatus::unclosed);
  EXPECT_FALSE(report.damaged());
  EXPECT_EQ(report.good_records, 10u);
}

// Cut the file at many places: every record that ends before the cut is read, the next one is reported.
TEST(RecordFormat, CutAnywhereReadsUpToTheLastCompleteRecord) {
  const auto path = temp_path("cut_src.rsrec");
  write_recording(path, 4);
  const auto bytes = read_bytes(path);
  auto r = Reader::open(path);
  ASSERT_TRUE(r);
  std::vector<std::size_t> ends;  // file offset just after each record
  FrameView f;
  while ((*r)->next(f) == ParseStatus::ok) {
    if (f.index > 0) ends.push_back(f.offset);
  }
  ends.push_back(bytes.size() - kChunkHeaderBytes - 8);  // the last record ends where the end marker starts
  ASSERT_EQ(ends.size(), 8u);
  const auto cut_path = temp_path("cut.rsrec");
  const std::size_t first = ends[0] - 2000;  // somewhere inside record 0 (colour records are 2352 bytes)
  for (std::size_t cut = first; cut < bytes.size(); cut += 37) {
    write_bytes(cut_path, std::vector<char>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut)));
    auto c = Reader::open(cut_path);
    ASSERT_TRUE(c) << c.error().message();
    const auto report = (*c)->scan();
    const auto complete =
        static_cast<std::uint64_t>(std::count_if(ends.begin(), ends.end(), [&](std::size_t e) { return e <= cut; }));
    EXPECT_EQ(report.good_records, complete) << "cut at " << cut;
    EXPECT_FALSE(report.damaged()) << report.message;
    EXPECT_TRUE(report.status == ParseStatus::truncated || report.status == ParseStatus::unclosed);
    if (complete < 8) {
      EXPECT_NE(report.message.find("record " + std::to_string(complete)), std::string::npos) << report.message;
    }
  }
}

TEST(RecordFormat, CutInsideTheHeaderFailsToOpenWithAClearError) {
  const auto path = temp_path("cut_header_src.rsrec");
  write_recording(path, 1);
  const auto bytes = read_bytes(path);
  const auto cut_path = temp_path("cut_header.rsrec");
  for (std::size_t cut : {0ul, 5ul, 16ul, 30ul, 60ul}) {
    write_bytes(cut_path, std::vector<char>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut)));
    auto r = Reader::open(cut_path);
    ASSERT_FALSE(r) << cut;
    EXPECT_NE(r.error().what().find(cut_path), std::string::npos);
  }
}

TEST(RecordFormat, FlippedByteIsCorruptionAtThatRecord) {
  const auto path = temp_path("flip_src.rsrec");
  write_recording(path, 4);
  const auto bytes = read_bytes(path);
  auto r = Reader::open(path);
  ASSERT_TRUE(r);
  std::vector<std::size_t> starts;
  FrameView f;
  while ((*r)->next(f) == ParseStatus::ok) starts.push_back(f.offset);
  starts.push_back(bytes.size() - kChunkHeaderBytes - 8);  // the end marker
  const auto bad_path = temp_path("flip.rsrec");
  std::mt19937 rng(7);
  for (std::size_t k = 0; k < starts.size() - 1; ++k) {
    // A byte in the chunk header, one in the metadata, one in the image.
    for (std::size_t at :
         {starts[k] + 3, starts[k] + kChunkHeaderBytes + 5, starts[k] + (starts[k + 1] - starts[k]) / 2 + rng() % 16}) {
      auto bad = bytes;
      bad[at] = static_cast<char>(bad[at] ^ 0x10);
      write_bytes(bad_path, bad);
      auto c = Reader::open(bad_path);
      ASSERT_TRUE(c);
      const auto report = (*c)->scan();
      EXPECT_EQ(report.status, ParseStatus::corrupt) << "flip at " << at;
      EXPECT_EQ(report.good_records, k) << "flip at " << at << ": " << report.message;
      EXPECT_NE(report.message.find("record " + std::to_string(k)), std::string::npos) << report.message;
    }
  }
}

TEST(RecordFormat, UnknownVersionAndForeignFileAreRefused) {
  const auto path = temp_path("version_src.rsrec");
  write_recording(path, 1);
  auto bytes = read_bytes(path);
  bytes[8] = 7;  // version field
  const auto bad_path = temp_path("version.rsrec");
  write_bytes(bad_path, bytes);
  auto r = Reader::open(bad_path);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), Errc::unsupported);
  EXPECT_NE(r.error().what().find("version 7"), std::string::npos) << r.error().what();
  write_bytes(bad_path, {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd', '!', '!', '!', '!', '!', '!'});
  auto r2 = Reader::open(bad_path);
  ASSERT_FALSE(r2);
  EXPECT_NE(r2.error().what().find("not a rangesift recording"), std::string::npos);
  EXPECT_FALSE(Reader::open(temp_path("does_not_exist.rsrec")));
}

}  // namespace
}  // namespace rangesift::record
