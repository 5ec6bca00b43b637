/* The page's capacities, in one place: the shim (snapff_page.c) sizes its buffers by them and
 * the Python binding exports them (snapff._core.PAGE_MAX_MODES), which page.py checks an axis
 * against before it makes a page; page.js reads them from the shim (page_max_modes()). */
#ifndef SNAPFF_PAGE_LIMITS_H
#define SNAPFF_PAGE_LIMITS_H

/* Most flexible modes of an axis the page holds. */
#define PAGE_MAX_MODES 8

#endif
