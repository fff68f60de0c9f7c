#include "io/VideoWriter.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/AtomicFile.h"
#include "common/Error.h"
#include "common/Parallel.h"
#include "io/VideoReader.h"

extern char** environ;

namespace fs = std::filesystem;

namespace weft {

namespace {
std::string lowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// The last lines ffmpeg wrote, for an error message.
std::string tailOf(const fs::path& log) {
  std::ifstream in(log);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  std::string tail;
  for (size_t i = lines.size() > 3 ? lines.size() - 3 : 0; i < lines.size(); ++i)
    tail += (tail.empty() ? "" : " / ") + lines[i];
  return tail.empty() ? "no message" : tail;
}
}  // namespace

bool VideoWriter::isVideoFile(const fs::path& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".mp4" || ext == ".mov" || ext == ".mkv" || ext == ".avi";
}

std::string VideoWriter::codecFor(const fs::path& path, const std::string& codec) {
  if (codec != "auto") return codec;
  const std::string ext = lowerExtension(path);
  return ext == ".mov" ? "prores" : ext == ".avi" ? "mjpeg" : "h264";
}

VideoWriter::VideoWriter(const fs::path& path, int width, int height, double fps,
                         const VideoOptions& options)
    : path_(path), width_(width), height_(height) {
  if (!isVideoFile(path))
    throw Error(path.string() + ": not a video file name (use .mp4, .mov, .mkv or .avi)");
  const std::string codec = codecFor(path, options.codec);
  if (codec != "h264" && codec != "prores" && codec != "mjpeg")
    throw Error(path.string() + ": video codec '" + codec +
                "' is unknown (use h264, prores, mjpeg or auto)");
  if (codec == "prores" && lowerExtension(path) != ".mov" && lowerExtension(path) != ".mkv")
    throw Error(path.string() + ": ProRes goes in a .mov (or .mkv) file");
  std::error_code ec;
  if (!path.parent_path().empty()) fs::create_directories(path.parent_path(), ec);
  const std::string stem = "." + path.stem().string() + ".tmp" + std::to_string(::getpid());
  temporary_ = path.parent_path() / (stem + path.extension().string());
  // The encoder's messages go where a full or read-only output disk cannot swallow them.
  static std::atomic<unsigned> logs{0};
  log_ = fs::temp_directory_path() /
         ("weft-ffmpeg-" + std::to_string(::getpid()) + "-" + std::to_string(logs++) + ".log");

  std::ostringstream size, rate;
  size << width << "x" << height;
  rate.precision(10);
  rate << fps;
  std::vector<std::string> args{
      "ffmpeg",   "-hide_banner", "-nostdin", "-loglevel", "error", "-y",       "-f", "rawvideo",
      "-pix_fmt", "rgb48le",      "-s",       size.str(),  "-r",    rate.str(), "-i", "pipe:0"};
  const bool audio = !options.audioFrom.empty() && fs::exists(options.audioFrom);
  audio_ = audio;
  if (audio) {
    args.insert(args.end(), {"-ss", std::to_string(options.audioStartSeconds), "-i",
                             options.audioFrom.string()});
    args.insert(args.end(), {"-map", "0:v", "-map", "1:a:0?", "-shortest"});
  }
  // 4:2:0 needs even sizes: pad by a pixel rather than refuse. BT.709 matrix, tagged as such
  // (setparams tags the frames, the only tag ProRes in .mov keeps).
  const std::string convert =
      "scale=out_color_matrix=bt709:out_range=tv,setparams=colorspace=bt709:color_primaries=bt709:"
      "color_trc=iec61966-2-1";
  if (codec == "h264") {
    args.insert(args.end(), {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2," + convert, "-c:v", "libx264",
                             "-preset", "medium", "-crf", "16", "-pix_fmt", "yuv420p"});
    if (lowerExtension(path) == ".mp4") args.insert(args.end(), {"-movflags", "+faststart"});
  } else if (codec == "prores") {
    args.insert(args.end(), {"-vf", convert, "-c:v", "prores_ks", "-profile:v", "3", "-vendor",
                             "apl0", "-pix_fmt", "yuv422p10le"});
  } else {
    args.insert(args.end(), {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "mjpeg", "-q:v", "2",
                             "-pix_fmt", "yuvj420p"});
  }
  args.insert(args.end(),
              {"-colorspace", "bt709", "-color_primaries", "bt709", "-color_trc", "iec61966-2-1"});
  if (audio)
    args.insert(args.end(), {"-c:a", codec == "prores" ? "pcm_s16le" : "aac", "-b:a", "192k"});
  args.push_back(temporary_.string());

  int sockets[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sockets) != 0)
    throw Error(path.string() + ": cannot start the encoder (" + std::strerror(errno) + ")");
  const int logFd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // posix_spawn, not fork: the caller may have many threads (Qt, LibTorch).
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, sockets[1], STDIN_FILENO);
  if (logFd >= 0) {
    posix_spawn_file_actions_adddup2(&actions, logFd, STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, logFd, STDERR_FILENO);
  }
  const int spawned = ::posix_spawnp(&encoder_, "ffmpeg", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(sockets[1]);
  if (logFd >= 0) ::close(logFd);
  input_ = sockets[0];
  if (spawned != 0) {
    encoder_ = -1;
    ::close(input_);
    input_ = -1;
    throw Error(path.string() + ": cannot run ffmpeg (" + std::strerror(spawned) +
                "); install it (Debian package ffmpeg)");
  }
}

VideoWriter::~VideoWriter() {
  if (encoder_ > 0) {  // never finished: stop the encoder and leave no partial file behind
    ::kill(encoder_, SIGKILL);
    finishEncoder();
    std::error_code ec;
    fs::remove(temporary_, ec);
  }
  std::error_code ec;
  fs::remove(log_, ec);
}

int VideoWriter::finishEncoder() {
  if (input_ >= 0) ::close(input_), input_ = -1;
  int status = 0;
  while (::waitpid(encoder_, &status, 0) < 0 && errno == EINTR) {
  }
  encoder_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

void VideoWriter::fail(const std::string& what) {
  if (encoder_ > 0) finishEncoder();
  // Asked before the partial file goes, which would free the space it filled.
  const std::string message =
      withDiskProblem(path_.string() + ": " + what + " (ffmpeg: " + tailOf(log_) + ")", path_);
  std::error_code ec;
  fs::remove(temporary_, ec);
  throw Error(message);
}

void VideoWriter::write(const Image& frame) {
  if (frame.width != width_ || frame.height != height_ || frame.channels < 3) {
    throw Error(path_.string() + ": frame of " + std::to_string(frame.width) + "x" +
                std::to_string(frame.height) + "x" + std::to_string(frame.channels) +
                " does not fit the video's " + std::to_string(width_) + "x" +
                std::to_string(height_) + " RGB");
  }
  if (encoder_ < 0) throw Error(path_.string() + ": the video is already closed");
  packed_.resize(static_cast<size_t>(width_) * height_ * 3);
  uint16_t* rgb = packed_.data();
  parallelRows(height_, [&](int first, int last) {
    for (int y = first; y < last; ++y)
      for (int x = 0; x < width_; ++x)
        for (int c = 0; c < 3; ++c) {
          // Rounded half up, in double where the half is exact: lround's value, without its call.
          const float v = std::clamp(frame.at(x, y, c), 0.0f, 1.0f) * 65535.0f;
          rgb[(static_cast<size_t>(y) * width_ + x) * 3 + c] =
              v >= 0.0f ? static_cast<uint16_t>(double(v) + 0.5) : 0;  // NaN: 0
        }
  });
  const char* data = reinterpret_cast<const char*>(rgb);
  size_t left = packed_.size() * sizeof(uint16_t);
  while (left > 0) {
    // MSG_NOSIGNAL: an encoder that died gives an error here, not a SIGPIPE that ends the program.
    const ssize_t sent = ::send(input_, data, left, MSG_NOSIGNAL);
    if (sent < 0 && errno == EINTR) continue;
    if (sent <= 0) fail("the encoder stopped");
    data += sent, left -= static_cast<size_t>(sent);
  }
  ++written_;
}

void VideoWriter::close() {
  if (encoder_ < 0) return;
  if (finishEncoder() != 0) fail("encoding failed");
  // ffmpeg has been seen to end well with a truncated file on a full disk: the file must play.
  try {
    const int frames = VideoReader::declaredFrameCount(temporary_);
    if (frames < (audio_ ? 1 : written_))
      fail("the video holds " + std::to_string(frames) + " of the " + std::to_string(written_) +
           " frames written");
  } catch (const Error& e) {
    if (fs::exists(temporary_)) fail("the finished video does not play");
    throw;
  }
  std::error_code ec;
  fs::rename(temporary_, path_, ec);
  if (ec) throw Error(path_.string() + ": cannot finish the video (" + ec.message() + ")");
}

}  // namespace weft
