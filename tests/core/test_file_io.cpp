#include "tangible/core/file_io.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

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
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    (void)e;
    ++entries;
  }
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
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1);
}

TEST(WriteFileAtomic, UnwritableFolderIsAnError) {
  Status s = write_file_atomic("/nonexistent-folder/x.bin", [](FileWriter&) { return Status{}; });
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message().find("/nonexistent-folder/x.bin"), std::string::npos);
}

// A writer killed in the middle of a write (SIGKILL: no clean-up runs) leaves the old file as
// it was and no file at the final path that a later run could take as valid.
TEST(WriteFileAtomic, KilledWriterLeavesTheOldFileWhole) {
  test::TempDir dir;
  const std::string path = dir.file("model.tgc");
  test::write_text_file(path, "old complete content");
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(ready[0]);
    (void)write_file_atomic(path, [&](FileWriter& w) {
      const std::string chunk(1 << 20, 'x');
      for (int i = 0; i < 8; ++i) w.write(chunk);  // past the writer's buffer: bytes reach the disk
      const char byte = 1;
      (void)!::write(ready[1], &byte, 1);
      ::pause();  // killed here, mid-write
      return Status{};
    });
    _exit(0);
  }
  close(ready[1]);
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1);
  close(ready[0]);
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(test::read_text_file(path), "old complete content");
  // What the killed writer left is only its temporary, under a name no reader looks for.
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "model.tgc" || name.rfind("model.tgc.tmp-", 0) == 0) << name;
  }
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
