// Tests of write_file_atomically's choice of what to replace (io.hpp): a regular file is
// replaced whole through a temporary and a rename, a link to one keeps the link, a device or
// a FIFO (or a link to one) is written in place, never replaced; stale temporaries of a
// killed writer are removed; same_file sees through links and relative paths.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "soilpen/errors.hpp"
#include "soilpen/io/io.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using soilpen::test::slurp;
using soilpen::test::spit;
using soilpen::test::TempDir;

namespace {

/// The names in `dir`, sorted.
std::vector<std::string> names(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

/// The id of a process that has exited and been reaped (no process has it now, unless the
/// kernel reuses it within the test, which needs a full cycle of the pid space).
pid_t dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

TEST(WriteFile, RegularFileReplacedWhole) {
  const TempDir dir;
  const fs::path file = dir / "out.json";
  spit(file, "old contents that are longer\n");
  soilpen::write_file_atomically(file, "new\n");
  EXPECT_EQ(slurp(file), "new\n");
  EXPECT_EQ(names(dir.path()), std::vector<std::string>{"out.json"});
}

TEST(WriteFile, CharacterDeviceWrittenInPlace) {
  ASSERT_TRUE(fs::is_character_file("/dev/null"));
  soilpen::write_file_atomically("/dev/null", "discarded\n");
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_FALSE(fs::exists("/dev/null.tmp." + std::to_string(::getpid())));
}

TEST(WriteFile, FifoWrittenThroughNotReplaced) {
  const TempDir dir;
  const fs::path fifo = dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] {
    std::ifstream in(fifo, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    received = s.str();
  });
  soilpen::write_file_atomically(fifo, "through the pipe\n");
  reader.join();
  EXPECT_EQ(received, "through the pipe\n");
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_EQ(names(dir.path()), std::vector<std::string>{"pipe"});
}

TEST(WriteFile, LinkToDeviceKeptAndWrittenThrough) {
  const TempDir dir;
  const fs::path link = dir / "null_link";
  fs::create_symlink("/dev/null", link);
  soilpen::write_file_atomically(link, "discarded\n");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(fs::read_symlink(link), fs::path("/dev/null"));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_EQ(names(dir.path()), std::vector<std::string>{"null_link"});
}

TEST(WriteFile, LinkToRegularFileKeepsTheLink) {
  const TempDir dir;
  fs::create_directories(dir / "real");
  const fs::path target = dir / "real" / "record.json";
  spit(target, "old\n");
  const fs::path link = dir / "link.json";
  fs::create_symlink(fs::path("real") / "record.json", link);  // relative link
  const fs::path link2 = dir / "link2.json";
  fs::create_symlink("link.json", link2);  // a chain of two
  soilpen::write_file_atomically(link2, "new\n");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link2)));
  EXPECT_EQ(slurp(target), "new\n");
  EXPECT_EQ(names(dir / "real"), std::vector<std::string>{"record.json"});
  EXPECT_EQ(names(dir.path()), (std::vector<std::string>{"link.json", "link2.json", "real"}));
}

TEST(WriteFile, DanglingLinkCreatesItsTarget) {
  const TempDir dir;
  const fs::path link = dir / "link.csv";
  fs::create_symlink("made.csv", link);
  soilpen::write_file_atomically(link, "x\n");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(slurp(dir / "made.csv"), "x\n");
}

TEST(WriteFile, StaleTemporariesOfDeadWritersRemoved) {
  const TempDir dir;
  const fs::path file = dir / "out.csv";
  const std::string dead = std::to_string(dead_pid());
  spit(dir / ("out.csv.tmp." + dead), "left by a killed run");
  spit(dir / "out.csv.tmp.1", "pid 1 is alive: kept");
  spit(dir / "out.csv.tmp.notapid", "not the pattern: kept");
  spit(dir / ("other.csv.tmp." + dead), "another target's: kept");
  soilpen::write_file_atomically(file, "data\n");
  EXPECT_EQ(slurp(file), "data\n");
  EXPECT_EQ(names(dir.path()), (std::vector<std::string>{"other.csv.tmp." + dead, "out.csv",
                                                         "out.csv.tmp.1", "out.csv.tmp.notapid"}));
}

TEST(WriteFile, InPlaceOrReplaced) {
  const TempDir dir;
  spit(dir / "regular", "x");
  fs::create_symlink("regular", dir / "to_regular");
  fs::create_symlink("/dev/stdout", dir / "to_stdout");
  EXPECT_TRUE(soilpen::written_in_place("/dev/null"));
  EXPECT_TRUE(soilpen::written_in_place("/dev/stdout"));
  EXPECT_TRUE(soilpen::written_in_place("/dev/fd/2"));
  EXPECT_TRUE(soilpen::written_in_place(dir / "to_stdout"));
  EXPECT_FALSE(soilpen::written_in_place(dir / "regular"));
  EXPECT_FALSE(soilpen::written_in_place(dir / "to_regular"));
  EXPECT_FALSE(soilpen::written_in_place(dir / "not_yet"));
}

TEST(WriteFile, DescriptorLinkWritesTheOpenFile) {
  // /dev/fd/N of a file opened here: the bytes go to that open file at its offset (after
  // what was written through it before), and the file is not replaced by name.
  const TempDir dir;
  const fs::path file = dir / "opened.txt";
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::write(fd, "head\n", 5), 5);
  struct stat before {};
  ASSERT_EQ(::stat(file.c_str(), &before), 0);
  soilpen::write_file_atomically("/dev/fd/" + std::to_string(fd), "tail\n");
  ::close(fd);
  struct stat after {};
  ASSERT_EQ(::stat(file.c_str(), &after), 0);
  EXPECT_EQ(before.st_ino, after.st_ino);
  EXPECT_EQ(slurp(file), "head\ntail\n");
}

TEST(WriteFile, FolderIsNotAFile) {
  const TempDir dir;
  fs::create_directories(dir / "sub");
  EXPECT_THROW(soilpen::write_file_atomically(dir / "sub", "x"), soilpen::InputError);
  EXPECT_EQ(names(dir.path()), std::vector<std::string>{"sub"});
}

TEST(WriteFile, SameFileThroughLinksAndPaths) {
  const TempDir dir;
  const fs::path a = dir / "a.toml";
  spit(a, "x");
  fs::create_symlink("a.toml", dir / "link.toml");
  fs::create_hard_link(a, dir / "hard.toml");
  spit(dir / "b.toml", "x");
  EXPECT_TRUE(soilpen::same_file(a, dir / "link.toml"));
  EXPECT_TRUE(soilpen::same_file(a, dir / "hard.toml"));
  EXPECT_TRUE(soilpen::same_file(a, dir / "." / "a.toml"));
  EXPECT_FALSE(soilpen::same_file(a, dir / "b.toml"));  // same contents, another file
  EXPECT_FALSE(soilpen::same_file(a, dir / "missing.toml"));
}

}  // namespace
