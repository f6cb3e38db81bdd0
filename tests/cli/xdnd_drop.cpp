// Drops files on a window the way a file manager does, through the XDND protocol (version 5):
// enter with text/uri-list, a position over the window, the drop, then the selection
// request answered with the files' URIs, until the target says it has finished.
//   accrete_xdnd_drop TITLE FILE...
// Waits up to a minute for a top-level window named TITLE on $DISPLAY; exits 0 once the
// target has taken the drop, 1 otherwise.
#include <X11/Xatom.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>

namespace {

using Clock = std::chrono::steady_clock;

Window findWindow(Display* display, Window parent, const std::string& title) {
  char* name = nullptr;
  if (XFetchName(display, parent, &name) && name) {
    const bool match = title == name;
    XFree(name);
    if (match)
      return parent;
  }
  Window root = 0, up = 0, *children = nullptr;
  unsigned count = 0;
  Window found = 0;
  if (XQueryTree(display, parent, &root, &up, &children, &count)) {
    for (unsigned i = 0; i < count && !found; ++i)
      found = findWindow(display, children[i], title);
    if (children)
      XFree(children);
  }
  return found;
}

// RFC 8089 file URI, everything but the unreserved characters and '/' percent-encoded.
std::string fileUri(const std::filesystem::path& path) {
  std::string uri = "file://";
  for (unsigned char c : std::filesystem::absolute(path).string()) {
    if (std::isalnum(c) || std::strchr("-._~/", c)) {
      uri += char(c);
    } else {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      uri += hex;
    }
  }
  return uri;
}

void sendClientMessage(Display* display, Window target, Atom type, const long (&data)[5]) {
  XEvent event{};
  event.xclient.type = ClientMessage;
  event.xclient.display = display;
  event.xclient.window = target;
  event.xclient.message_type = type;
  event.xclient.format = 32;
  for (int i = 0; i < 5; ++i)
    event.xclient.data.l[i] = data[i];
  XSendEvent(display, target, False, NoEventMask, &event);
  XFlush(display);
}

} // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: accrete_xdnd_drop TITLE FILE...\n");
    return 2;
  }
  Display* display = XOpenDisplay(nullptr);
  if (!display) {
    std::fprintf(stderr, "xdnd_drop: cannot open the display\n");
    return 1;
  }
  const Window root = DefaultRootWindow(display);
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  Window target = 0;
  while (!(target = findWindow(display, root, argv[1]))) {
    if (Clock::now() > deadline) {
      std::fprintf(stderr, "xdnd_drop: no window named %s\n", argv[1]);
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  auto atom = [&](const char* name) { return XInternAtom(display, name, False); };
  const Atom aware = atom("XdndAware"), enter = atom("XdndEnter"), position = atom("XdndPosition"),
             status = atom("XdndStatus"), drop = atom("XdndDrop"), finished = atom("XdndFinished"),
             selection = atom("XdndSelection"), copy = atom("XdndActionCopy"),
             uriList = atom("text/uri-list");
  // The target announces XDND once it is mapped and ready for events.
  for (;;) {
    Atom type = 0;
    int format = 0;
    unsigned long items = 0, after = 0;
    unsigned char* value = nullptr;
    const bool ready = XGetWindowProperty(display, target, aware, 0, 1, False, XA_ATOM, &type,
                                          &format, &items, &after, &value) == Success &&
                       items == 1;
    if (value)
      XFree(value);
    if (ready)
      break;
    if (Clock::now() > deadline) {
      std::fprintf(stderr, "xdnd_drop: the window does not accept drops\n");
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  std::string uris;
  for (int i = 2; i < argc; ++i)
    uris += fileUri(argv[i]) + "\r\n";
  const Window source = XCreateSimpleWindow(display, root, 0, 0, 1, 1, 0, 0, 0);
  XSetSelectionOwner(display, selection, source, CurrentTime);
  XWindowAttributes attributes{};
  XGetWindowAttributes(display, target, &attributes);
  int x = 0, y = 0;
  Window child = 0;
  XTranslateCoordinates(display, target, root, attributes.width / 2, attributes.height / 2, &x, &y,
                        &child);

  const long version = 5;
  sendClientMessage(display, target, enter, {long(source), version << 24, long(uriList), 0, 0});
  sendClientMessage(display, target, position,
                    {long(source), 0, (long(x) << 16) | long(y), CurrentTime, long(copy)});
  bool dropped = false;
  while (Clock::now() < deadline) {
    if (!XPending(display)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    XEvent event;
    XNextEvent(display, &event);
    if (event.type == ClientMessage && event.xclient.message_type == status && !dropped) {
      if (!(event.xclient.data.l[1] & 1)) {
        std::fprintf(stderr, "xdnd_drop: the window refused the files\n");
        return 1;
      }
      sendClientMessage(display, target, drop, {long(source), 0, CurrentTime, 0, 0});
      dropped = true;
    } else if (event.type == SelectionRequest) {
      // The target asks for the files: write them into its property and say so.
      const XSelectionRequestEvent& request = event.xselectionrequest;
      XEvent reply{};
      reply.xselection.type = SelectionNotify;
      reply.xselection.display = display;
      reply.xselection.requestor = request.requestor;
      reply.xselection.selection = request.selection;
      reply.xselection.target = request.target;
      reply.xselection.time = request.time;
      reply.xselection.property = None;
      if (request.target == uriList) {
        XChangeProperty(display, request.requestor, request.property, uriList, 8, PropModeReplace,
                        reinterpret_cast<const unsigned char*>(uris.data()), int(uris.size()));
        reply.xselection.property = request.property;
      }
      XSendEvent(display, request.requestor, False, NoEventMask, &reply);
      XFlush(display);
    } else if (event.type == ClientMessage && event.xclient.message_type == finished) {
      XCloseDisplay(display);
      return 0;
    }
  }
  std::fprintf(stderr, "xdnd_drop: the window did not take the drop\n");
  return 1;
}
