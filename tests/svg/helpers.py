"""Shared test helpers: walk a Scene into (node, world transform, opacity) rows."""
from frontend.scene import Group
from frontend.svg import load_scene


def leaves(scene):
    """Every Shape and Image in draw order, with its world transform and the product of the
    opacities of the groups around it."""
    out = []
    stack = [(iter(scene.root.children), scene.root.transform, scene.root.opacity)]
    while stack:
        it, t, op = stack[-1]
        c = next(it, None)
        if c is None:
            stack.pop()
        elif isinstance(c, Group):
            stack.append((iter(c.children), t @ c.transform, op * c.opacity))
        else:
            out.append((c, t @ c.transform, op))
    return out


def svg(body, attrs='viewBox="0 0 200 200"', **kw):
    doc = ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
           '%s>%s</svg>' % (attrs, body))
    return load_scene(doc.encode(), **kw)

