#pragma once
// The value of one base64 digit (RFC 4648's standard alphabet), or -1:
// shared by the VTK XML reader and the viewer's mesh uploads.
namespace vol2::io {

inline int base64Digit(unsigned char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

}  // namespace vol2::io
