"""A page photographed at an angle, rectified from its four corners: ewa beside
cv2.warpPerspective, written side by side (left ewa, right cv2's bilinear).

usage: python scripts/rectify_page.py PHOTO OUT   (scripts/demo.sh runs it on the demo's
photo, demo/demo_page_photo.png)"""

import sys

import cv2
import numpy as np

import ewa


def main(photo_path, out_path):
    photo = cv2.imread(photo_path, cv2.IMREAD_UNCHANGED)
    if photo is None:
        sys.exit(f"rectify_page: cannot read {photo_path}")
    # The page's corners in the photo, and where they go: a 450x600 page.
    corners = np.float32([[430, 60], [850, 90], [1010, 650], [250, 640]])
    page = np.float32([[0, 0], [449, 0], [449, 599], [0, 599]])
    M = cv2.getPerspectiveTransform(corners, page)

    flat = ewa.warpPerspective(photo, M, (450, 600), borderMode=cv2.BORDER_REPLICATE)
    bilinear = cv2.warpPerspective(photo, M, (450, 600), flags=cv2.INTER_LINEAR,
                                   borderMode=cv2.BORDER_REPLICATE)
    if not cv2.imwrite(out_path, np.hstack([flat, bilinear])):
        sys.exit(f"rectify_page: cannot write {out_path}")
    print(f"rectify_page: {out_path} (left ewa on {ewa.deviceName()}, right cv2 bilinear)")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
