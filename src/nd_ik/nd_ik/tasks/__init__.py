"""Task definitions for closed-loop IK: each task maps a configuration to an error and a Jacobian."""

from nd_ik.tasks.base import Task, TaskError
from nd_ik.tasks.com_task import ComTask
from nd_ik.tasks.frame_task import FrameTask
from nd_ik.tasks.stack import TaskStack

__all__ = ["ComTask", "FrameTask", "Task", "TaskError", "TaskStack"]
