#include "tangible/core/file_io.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "../support/test_support.h"

namespace tangible {
namespace {

TEST(WriteFileAtomic, WritesAndRenames) {
  test::TempDir dir;
  const std::string path = dir.file("out.bin");
  Status s = write_file_atomic(path, [](FileWriter& w) {
    w.write(std::string("hello"));
    return Status{};
  });
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(test::read_text_file(path), "hello");
  // No temporary left beside it.
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) { (void)e; ++entries; }
  EXPECT_EQ(entries, 1);
}

TEST(WriteFileAtomic, FailingProducerLeavesOldFileUntouched) {
  test::TempDir dir;
  const std::string path = dir.file("out.bin");
  test::write_text_file(path, "old");
  Status s = write_file_atomic(path, [](FileWriter& w) {
    w.write(std::string("partial new content"));
    return Status(make_error("producer gave up"));
  });
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().reason, "producer gave up");
  EXPECT_EQ(test::read_text_file(path), "old");
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) { (void)e; ++entries; }
  EXPECT_EQ(entries, 1);
}

TEST(WriteFileAtomic, UnwritableFolderIsAnError) {
  Status s = write_file_atomic("/nonexistent-folder/x.bin", [](FileWriter&) { return Status{}; });
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message().find("/nonexistent-folder/x.bin"), std::string::npos);
}

TEST(MappedFile, MapsContentAndReportsMissingFile) {
  test::TempDir dir;
  const std::string path = dir.file("in.txt");
  test::write_text_file(path, "abc");
  auto mapped = MappedFile::open(path);
  ASSERT_TRUE(mapped.has_value());
  ASSERT_EQ(mapped->bytes().size(), 3u);
  EXPECT_EQ(static_cast<char>(mapped->bytes()[1]), 'b');

  auto missing = MappedFile::open(dir.file("missing.txt"));
  ASSERT_FALSE(missing.has_value());
  EXPECT_NE(missing.error().message().find("missing.txt: cannot open"), std::string::npos);
}

}  // namespace
}  // namespace tangible
